# Section IV-2 on the iiwa 14: Scenario 1 while the end effector is pushed during the approach (the
# operator grabbing the arm). A push along +y and down for 0.2 s at t = 0.1 s, in free motion: the
# velocity servo gives way (it is a damper, Kd = 2 M_jj omega_s, with no position stiffness), the
# arm is displaced, and the DS, closed on the measured state, re-plans from where the arm is. Campaigns draw the push's direction at random (same magnitude).
base: leave
name: push
paper: null   # the paper's tables have no such task
description: >-
  Scenario 1 with a push on the tool during the approach; the closed loop recovers and still
  touches once at x^c and leaves at x^l.
push:
  force: [0.0, 10.0, -10.0]   # N, world
  start: 0.1                  # s
  duration: 0.2               # s
  random_direction: true
