# Table I, Scenario 1 at the paper's scale on the iiwa 14: starts drawn from a box of the paper's size
# (+-0.2 x +-0.4 x +-0.1 m) above a table top at z = 0.1 m, the task along +y at x = 0.5 m
# (`drake-contact reach table1_leave`: the share of the box that can do the whole task, and the
# arm's normal limits there). Everything else is `leave`'s law (Proposition 1's rho and omega,
# the approach depth, the held preload, the departure lead); the nominal DS is leave's design
# with its normal axis slower (0.5 1/s) so that the highest start (0.4 m above the table) still
# enters the transition region at <= rho omega: Eq 26 keeps a margin of >= 13 mm over the box
# (ideal), and the lowest start (0.2 m above) enters at ~0.05 m/s and creeps longer.
# Measured numbers: README, section "Campaigns".
base: leave
name: table1_leave
description: >-
  Table I, Scenario 1 at the paper's scale: starts in a +-0.2 x +-0.4 x +-0.1 m box (its feasible
  part) above a table top at z = 0.1 m; touch x^c, slide, leave at x^l.
surface:
  normal: [0.0, 0.0, 1.0]
  point: [0.8, 0.0, 0.1]   # the centre of the table top (the plane z = 0.1 m)
nominal:
  # leave's nominal DS (see leave.yaml) with the normal axis at 0.5 1/s (damping ratio 0.3).
  D: [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.3]]
  K: [[2.25, 0.0, 0.0], [0.0, 2.25, 0.0], [0.0, -0.3, 0.25]]
  target: [0.5, 0.0, 0.11]   # x^t: 10 mm above x^c
initial_position: [0.5, 0.0, 0.4]
initial_position_range: [0.2, 0.4, 0.1]   # m: Table I's spread
initial_position_draw: feasible           # campaigns redraw a start whose whole task is infeasible
contact_point: [0.5, 0.0, 0.1]
leave_point: [0.5, 0.25, 0.1]
duration: 17.0   # s: entry by ~5 s, the touch by ~14 s from the lowest starts, then slide and lift
