# `leave` with Section IV's nominal DS (issue 12 item 4): f = -40 xdot - K (x - x^t), K's last row
# [4000, 4000, 400], written in the task's frame [t1, t2, n] (t2 along the start's tangential error,
# so that the coupling pulls the tool toward the table as it does for the paper's starts) and
# time-scaled at load (nominal.form: paper) by the one c that makes its path from the start down to
# the transition region peak at peak_speed or peak_acceleration, whichever binds; scenario.yaml
# records the derived D and K. Everything else is `leave`.
base: leave
name: leave_paper
description: >-
  Scenario 1 with the paper's nominal DS (Section IV: critically damped at 20 c 1/s with the coupled
  normal row), time-scaled to this arm's speed and Eq 26's entry speed.
nominal:
  form: paper
  peak_speed: 0.2           # m/s: an entry speed below the arm's vn_max (leave's normal_limits)
  peak_acceleration: 2.5    # m/s^2: an acceleration the arm follows on the way down
