"""The contact controller on a robot, over LCM through Drake's iiwa messages, as Drake's
``examples/hardware_sim`` does: a robot side (``robot``: the simulated arm and its driver,
``drivers``; or the real ``drake-iiwa-driver``) and a controller side (``control``: the same
controller as the station, fed by the status and an F/T channel, ``wrist_force``), stepped once
per status (``loop``) within the safety rules (``safety``), analysed like a simulated run
(``analysis``); both in one process for the tests (``lockstep``)."""
