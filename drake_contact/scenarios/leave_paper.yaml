# `leave` with Section IV's nominal DS (issue 12 item 4): f = -40 xdot - K (x - x^t), K's last row
# [4000, 4000, 400], written in the task's frame [t1, t2, n] (t2 along the start's tangential error,
# so that the coupling pulls the tool toward the table as it does for the paper's starts) and
# time-scaled at load (nominal.form: paper) by the one c that makes its path from the start down to
# the transition region peak at 0.2 m/s or 2.5 m/s^2, whichever binds. 2.5 m/s^2 is the peak the
# arm followed under leave's earlier nominal DS (joint 4 at 76 % of its limit); 0.2 m/s is an entry
# speed that keeps Eq 26 above the table with leave's Proposition 1 values (rho = 0.109 m, omega =
# 1.97 1/s: vn reaches delta above the table iff |vn0| < omega rho + |delta| = 0.224 m/s; measured
# entry 0.178 m/s, margin 24 mm). The speed binds: c = 0.0107, D = 0.427, K = 0.0456 with the
# coupling 0.456 (1/s, 1/s^2), a time constant 1 / (20 c) = 4.7 s. Everything else is `leave`.
base: leave
name: leave_paper
description: >-
  Scenario 1 with the paper's nominal DS (Section IV: critically damped at 20 c 1/s with the coupled
  normal row), time-scaled to this arm's speed and Eq 26's entry speed.
nominal:
  form: paper
  peak_speed: 0.2           # m/s
  peak_acceleration: 2.5    # m/s^2
