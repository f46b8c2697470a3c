"""The robot side's drivers, dispatched in one place (``ApplyRobotDrivers``): Drake's own
``IiwaDriver`` through ``ApplyDriverConfigs``, or the station's servo behind the iiwa's LCM
messages (``StationServoDriver``)."""

from __future__ import annotations

from collections import deque

import numpy as np
from drake import lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.manipulation import (
    ApplyDriverConfigs,
    IiwaCommandReceiver,
    IiwaControlMode,
    IiwaDriver,
    IiwaStatusSender,
)
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import LeafSystem
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import Adder, Demultiplexer, FirstOrderLowPassFilter, Gain

from drake_contact.scenario.schema import StationServoDriver

#: The iiwa's channels (Drake's driver and the real one): a bus's ``channel_suffix`` renames both.
STATUS_CHANNEL = "IIWA_STATUS"
COMMAND_CHANNEL = "IIWA_COMMAND"


def robot_drivers(setup) -> dict:
    """The scenario's ``model_drivers``, or its station's own (``StationEntry.drivers``); raises
    ValueError naming ``station`` for a station without a hardware path."""
    scenario = setup.scenario
    if scenario.model_drivers:
        return dict(scenario.model_drivers)
    if setup.station.drivers is None:
        raise ValueError(
            f"station = {scenario.station!r} is invalid for the hardware commands: allowed a "
            "station with a robot-side driver (iiwa)"
        )
    return setup.station.drivers(scenario)


def servo_bandwidth_of(driver, scenario) -> float:
    """A ``StationServoDriver``'s servo bandwidth (rad/s): its own, or the scenario's."""
    w = driver.servo_bandwidth
    return scenario.controller.servo_bandwidth if w is None else float(w)


def BeforeFinalize(plant, drivers: dict, *, arm, scenario) -> None:
    """What a driver needs of the plant before ``Finalize``: a ``StationServoDriver``'s velocity
    servo gains on its arm's actuators (``controllers.SetVelocityServoGains``)."""
    from drake_contact.controllers import SetVelocityServoGains
    from drake_contact.stations.arm import nominal_mass_matrix_diagonal

    for name, driver in drivers.items():
        if isinstance(driver, StationServoDriver):
            SetVelocityServoGains(
                plant, arm=plant.GetModelInstanceByName(name),
                joint_actuators=arm.joint_actuators, M_jj=nominal_mass_matrix_diagonal(arm),
                servo_bandwidth=servo_bandwidth_of(driver, scenario),
            )  # fmt: skip


def ApplyRobotDrivers(builder, drivers: dict, *, plant, models, lcm_buses, setup) -> dict:
    """Adds each driver of ``drivers`` (``{model instance: config}``) to ``builder`` on the
    finalized ``plant``: Drake's ``IiwaDriver`` through ``ApplyDriverConfigs`` (``models``, the
    ``ModelInstanceInfo`` of the directives; its parser with the project's package map, so no
    remote package is asked for), a ``StationServoDriver`` through ``AddStationServoDriver``.
    Returns ``{model instance: the systems a start needs}``."""
    from drake_contact.resources import package_map_networking_allowed

    drake_configs = {k: v for k, v in drivers.items() if isinstance(v, IiwaDriver)}
    if drake_configs:
        with package_map_networking_allowed():
            ApplyDriverConfigs(
                driver_configs=drake_configs, sim_plant=plant, models_from_directives=models,
                lcm_buses=lcm_buses, builder=builder,
            )  # fmt: skip
    added = {}
    for name, driver in drivers.items():
        if isinstance(driver, StationServoDriver):
            lcm = lcm_buses.Find(f"StationServoDriver for {name}", driver.lcm_bus)
            added[name] = AddStationServoDriver(
                builder, driver, plant=plant, instance=plant.GetModelInstanceByName(name),
                lcm=lcm, setup=setup,
            )  # fmt: skip
    return added


class StatusStateSample(LeafSystem):
    """The ``[q, v]`` a command answers: the states the status carried (captured by a publish
    event at each status instant, as the status publisher reads them), the one at the command's
    ``command_time``.

    .. pydrake_system::

        name: StatusStateSample
        input_ports:
        - state
        - command_time
        - q_cmd
        output_ports:
        - status_state

    A command one period late (its successor lost or late) lets the arm coast at its velocity
    (the state asking ``q_cmd`` for no acceleration); an older one (none came since) is realized
    from the newest state: the arm goes to its position and holds there, as a driver holds its
    last command. The captured
    states are a short history held by the system, not by its context (a helper of the
    simulated robot, whose publish events cannot write the context): ``SetStart`` resets it.
    """

    def __init__(self, num_states: int, *, period: float):
        super().__init__()
        self._state = self.DeclareVectorInputPort("state", num_states)
        self._time = self.DeclareVectorInputPort("command_time", 1)
        self._q_cmd = self.DeclareVectorInputPort("q_cmd", num_states // 2)
        self._h = float(period)
        self._half = 0.5 * float(period)
        self._history = deque(maxlen=4)  # (status time, state), newest last
        self.DeclarePeriodicPublishEvent(period, 0.0, self.Capture)
        self.DeclareVectorOutputPort("status_state", num_states, self.CalcState)

    def Capture(self, context):
        self._history.append((context.get_time(), self._state.Eval(context).copy()))

    def CalcState(self, context, output):
        t_command = self._time.Eval(context)[0]
        history = list(self._history)
        # A command answers the latest status, or the one before while the latest's answer is on
        # its way: realized from the state it answers.
        for t, x in history[-2:]:
            if abs(t - t_command) < self._half:
                output.SetFromVector(x)
                return
        newest = history[-1][1]
        if len(history) >= 3 and abs(history[-3][0] - t_command) < self._half:
            # One period late (its successor lost or late): the arm coasts at its velocity, the
            # state that makes the command ask for no acceleration.
            n = len(newest) // 2
            q_cmd = self._q_cmd.Eval(context)
            output.SetFromVector(np.concatenate([q_cmd - self._h * newest[n:], newest[n:]]))
            return
        # Older (no command came since): the servo takes the arm to the commanded position and
        # holds it there, as a driver holds its last command.
        output.SetFromVector(newest)

    def SetStart(self, x0) -> None:
        """The history: the state ``x0`` at time 0."""
        self._history.clear()
        self._history.append((0.0, np.asarray(x0, float).copy()))


def AddStationServoDriver(builder, driver: StationServoDriver, *, plant, instance, lcm, setup):
    """The station's servo behind the iiwa's LCM messages, on ``instance`` of ``plant`` (its
    velocity-servo gains set before ``Finalize``: ``BeforeFinalize``).

    ``IIWA_COMMAND`` (``LcmSubscriberSystem``, C++ messages) -> ``IiwaCommandReceiver``
    (position and torque; the measured position until the first command) -> a
    ``StatusServoCommand`` from the state the command's status carried (``StatusStateSample``,
    by the command's time) into the plant's desired state, and ``InverseDynamics`` of its
    acceleration plus the commanded torque into the actuation; the plant's state, commanded
    position and torque and the contact's joint torques low-passed by
    ``driver.ext_joint_filter_tau`` -> ``IiwaStatusSender`` -> ``IIWA_STATUS`` every
    ``driver.lcm_status_period``. Returns ``{"servo": ..., "sample": ...}`` (their first
    samples: ``SetStationServoDriverState``)."""
    from drake_contact.controllers.control_loop import SERVO_DAMPING
    from drake_contact.systems.joint_servo_command import StatusServoCommand

    n = plant.num_positions(instance)
    h = float(driver.lcm_status_period)
    scenario = setup.scenario
    subscriber = builder.AddNamedSystem(
        "iiwa_command_subscriber",
        LcmSubscriberSystem.Make(COMMAND_CHANNEL, lcmt_iiwa_command, lcm, use_cpp_serializer=True),
    )
    receiver = builder.AddNamedSystem(
        "iiwa_command_receiver", IiwaCommandReceiver(n, IiwaControlMode.kPositionAndTorque)
    )
    builder.Connect(subscriber.get_output_port(), receiver.get_message_input_port())
    arm_state = plant.get_state_output_port(instance)
    split = builder.AddNamedSystem("iiwa_state", Demultiplexer(2 * n, n))
    builder.Connect(arm_state, split.get_input_port())
    builder.Connect(split.get_output_port(0), receiver.GetInputPort("position_measured"))
    sample = builder.AddNamedSystem("status_state", StatusStateSample(2 * n, period=h))
    builder.Connect(arm_state, sample.GetInputPort("state"))
    builder.Connect(receiver.GetOutputPort("time"), sample.GetInputPort("command_time"))
    builder.Connect(receiver.GetOutputPort("position"), sample.GetInputPort("q_cmd"))
    servo = builder.AddNamedSystem(
        "servo_command",
        StatusServoCommand(
            n, h, SERVO_DAMPING * servo_bandwidth_of(driver, scenario), plant.time_step()
        ),
    )
    builder.Connect(receiver.GetOutputPort("position"), servo.GetInputPort("q_cmd"))
    builder.Connect(sample.get_output_port(), servo.GetInputPort("status_state"))
    builder.Connect(arm_state, servo.GetInputPort("state"))
    builder.Connect(
        servo.GetOutputPort("desired_state"), plant.get_desired_state_input_port(instance)
    )
    control = setup.station.make_control_plant(gravity=scenario.gravity)
    feedforward = builder.AddNamedSystem("feedforward", InverseDynamics(control))
    feedforward.control_plant = control  # the binding keeps no reference to its plant
    builder.Connect(
        servo.GetOutputPort("desired_acceleration"),
        feedforward.get_input_port_desired_acceleration(),
    )
    builder.Connect(sample.get_output_port(), feedforward.get_input_port_estimated_state())
    actuation = builder.AddNamedSystem("actuation", Adder(2, n))
    builder.Connect(feedforward.get_output_port(), actuation.get_input_port(0))
    builder.Connect(receiver.GetOutputPort("torque"), actuation.get_input_port(1))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port(instance))
    _AddStatusPublisher(
        builder, driver, plant=plant, instance=instance, lcm=lcm, split=split,
        position_commanded=receiver.GetOutputPort("position"),
        torque_commanded=actuation.get_output_port(),
    )  # fmt: skip
    return {"servo": servo, "sample": sample}


def _AddStatusPublisher(
    builder, driver, *, plant, instance, lcm, split, position_commanded, torque_commanded
):
    """``IiwaStatusSender`` -> ``IIWA_STATUS`` every ``driver.lcm_status_period``: measured and
    commanded positions, the velocity, the commanded torque (the iiwa's sign: negated) and the
    contact's joint torques low-passed by ``driver.ext_joint_filter_tau``."""
    n = plant.num_positions(instance)
    status = builder.AddNamedSystem("iiwa_status_sender", IiwaStatusSender(n))
    builder.Connect(position_commanded, status.get_position_commanded_input_port())
    builder.Connect(split.get_output_port(0), status.get_position_measured_input_port())
    builder.Connect(split.get_output_port(1), status.get_velocity_estimated_input_port())
    negated = builder.AddNamedSystem("iiwa_torque_sign", Gain(-1.0, n))
    builder.Connect(torque_commanded, negated.get_input_port())
    builder.Connect(negated.get_output_port(), status.get_torque_commanded_input_port())
    builder.Connect(negated.get_output_port(), status.get_torque_measured_input_port())
    external = builder.AddNamedSystem(
        "iiwa_external_torque", FirstOrderLowPassFilter(driver.ext_joint_filter_tau, n)
    )
    builder.Connect(
        plant.get_generalized_contact_forces_output_port(instance), external.get_input_port()
    )
    builder.Connect(external.get_output_port(), status.get_torque_external_input_port())
    publisher = builder.AddNamedSystem(
        "iiwa_status_publisher",
        LcmPublisherSystem.Make(
            STATUS_CHANNEL, lcmt_iiwa_status, lcm, publish_period=driver.lcm_status_period,
            use_cpp_serializer=True,
        ),
    )  # fmt: skip
    builder.Connect(status.get_output_port(), publisher.get_input_port())


def SetStationServoDriverState(added: dict, root_context, x0) -> None:
    """Starts a ``StationServoDriver``'s samples (the servo's tick sample, the status states) at
    the arm's state ``x0`` in ``root_context``."""
    from drake_contact.systems.joint_servo_command import SetJointServoSample

    x0 = np.asarray(x0, float)
    SetJointServoSample(added["servo"], root_context, x0)
    added["sample"].SetStart(x0)
