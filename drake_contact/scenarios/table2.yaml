# Table II at the paper's start spread on the iiwa 14: `uncertain`'s law (Eq 16 at every entry with
# eta_bar, rho as in Table II, the force latch, the anchor at the touch) on table1_leave's task and
# nominal DS, with the paper's start box [-0.5 +- 0.1, -0.1 +- 0.3, 0.8 +- 0.2] mapped as table1_*
# and fender map theirs (the paper's arm reaches along -x, this one along +x: x mirrored, y and the
# half-widths kept). Every start must lie at least rho above the believed table (the box's lowest
# start at rho, `studies.reach.box_of`), so the believed table top is the plane z = 0 and the box is
# centred 0.4 m above it. A campaign draws eta uniformly in [-eta_bar, eta_bar], then each start from
# the part of the box where the whole task is feasible on that trial's true table
# (`studies.reach.draw_start`). The campaign's results: docs/results/table2.md.
base: uncertain
name: table2
paper: table2
description: >-
  Table II at the paper's start spread: starts in a +-0.1 x +-0.3 x +-0.2 m box (its feasible part)
  above a table top eta above or below where the controller believes it; touch, slide along the
  true table, leave at x^l.
surface:
  point: [0.8, 0.0, 0.0]   # the centre of the believed table top (the plane z = 0)
nominal:
  # table1_leave's nominal DS (see table1_leave.yaml), its target 40 mm above x^c.
  D: [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.54]]
  K: [[2.25, 0.0, 0.0], [0.0, 2.25, 0.0], [0.0, -0.3, 0.81]]
  target: [0.5, 0.0, 0.04]
initial_position: [0.5, -0.1, 0.4]
initial_position_range: [0.1, 0.3, 0.2]   # m: Table II's spread
initial_position_draw: feasible           # for each trial's eta: the whole task on its true table
contact_point: [0.5, 0.0, 0.0]
leave_point: [0.5, 0.25, 0.0]
