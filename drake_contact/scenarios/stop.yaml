# Section IV, Scenario 2 (Fig. 1b) on the iiwa 14: touch x^c, slide, stop at x^s on the table.
#
# The same arm, table, start, nominal DS and law as leave.yaml (see its comments for the layout and
# the choice of each number); only the task differs: x* switches from x^c to x^s at contact (Eq. 8)
# and the law keeps the tool on the table there. Measured: touch at x^c after ~7.4 s at about
# -0.001 m/s, then the tangential law (critically damped at omega) brings the tool to x^s, within
# 2 mm (the STOPPED latch) by ~12.5 s.
base: leave
name: stop
paper: table1_setup1_scenario2
description: >-
  Scenario 2 (Fig. 1b): the iiwa 14 holds its tool normal to a table top, approaches under a coupled
  nominal DS, the inelastic law brings the normal velocity to delta before the touch at x^c, and the
  tool slides to the stop point x^s and stays there.
leave_point: null           # no departure: the tool stays at x^s
stop_point: [0.45, 0.25, 0.3]
duration: 15.0   # s: the touch at ~7.4 s (later from farther starts), ~5 s of slide to x^s
