# Table I, Scenario 1 at the paper's scale on the iiwa 14: starts drawn from a box of the paper's size
# (+-0.2 x +-0.4 x +-0.1 m) above a table top at z = 0.1 m, the task along +y at x = 0.5 m
# (`drake-contact reach table1_leave`: the share of the box that can do the whole task, and the
# arm's normal limits over those tasks' paths). rho and omega are Proposition 1's from those limits;
# the box is centred 0.3 m above the table. The rest of the law is `leave`'s (Eq 16 at every entry,
# approach depth, the force row sized on the tool, the unloading departure); the nominal DS is
# leave's design with the normal axis at 0.9 1/s and a damping ratio of 0.3 (leave's: 0.4), lower so
# that the unmodulated DS from the box's low starts hits the table hard enough to land again after
# its rebound: M = I is compared on the bounce it makes, not on a tool that settles above the table.
# The campaigns' results: docs/results/table1.md.
base: leave
name: table1_leave
description: >-
  Table I, Scenario 1 at the paper's scale: starts in a +-0.2 x +-0.4 x +-0.1 m box (its feasible
  part) above a table top at z = 0.1 m; touch x^c, slide, leave at x^l.
modulation:
  normal_limits: [0.2675, 1.52]   # m/s, m/s^2: `drake-contact reach table1_leave`, "held"
surface:
  normal: [0.0, 0.0, 1.0]
  point: [0.8, 0.0, 0.1]   # the centre of the table top (the plane z = 0.1 m)
nominal:
  # leave's nominal DS (see leave.yaml) with the normal axis at 0.9 1/s (damping ratio 0.3).
  D: [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.54]]
  K: [[2.25, 0.0, 0.0], [0.0, 2.25, 0.0], [0.0, -0.3, 0.81]]
  target: [0.5, 0.0, 0.14]   # x^t: 40 mm above x^c: a less damped normal row than leave's (see leave.yaml)
initial_position: [0.5, 0.0, 0.4]
initial_position_range: [0.2, 0.4, 0.1]   # m: Table I's spread
initial_position_draw: feasible           # campaigns redraw a start whose whole task is infeasible
contact_point: [0.5, 0.0, 0.1]
leave_point: [0.5, 0.25, 0.1]
duration: 17.0   # s: the slowest start's touch, slide and lift-off within the run
