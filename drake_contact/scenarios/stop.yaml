# Section IV, Scenario 2 (Fig. 1b) on the iiwa 14: touch x^c, slide, stop at x^s on the table.
#
# The same arm, table, start, nominal DS and law as leave.yaml (see its comments for the layout and
# the choice of each number); only the task differs: x* switches from x^c to x^s at contact (Eq. 8),
# the tangential law (critically damped at omega) brings the tool to x^s, STOPPED latches within
# stop_tolerance of it across the normal, and the force row keeps the preload there.
base: leave
name: stop
paper: table1_setup1_scenario2
description: >-
  Scenario 2 (Fig. 1b): the iiwa 14 holds its tool normal to a table top, approaches under a coupled
  nominal DS, the inelastic law brings the normal velocity to delta before the touch at x^c, and the
  tool slides to the stop point x^s and stays there.
leave_point: null           # no departure: the tool stays at x^s
stop_point: [0.45, 0.25, 0.3]
duration: 15.0   # s: the touch, the slide to x^s and a hold there, from the campaign's starts
