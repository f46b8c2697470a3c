# Scenario 1 (leave) on the UR5e (models/ur5e.sdf, Universal Robots' published DH parameters and
# link masses): the same table, task and law as `leave`, through the same generic controller
# (drake_contact/controllers/), on a 6-joint arm welded at the world origin.
base: leave
name: ur5e_leave
station: ur5e
description: >-
  Scenario 1 (Fig. 1a) on a UR5e: the tool held normal to the table top, the inelastic law brings
  the normal velocity to delta before the touch at x^c, the tool slides and departs at x^l; with
  M = I it hits the table and bounces.
# leave's law and nominal DS as they were designed for the iiwa's previous placement (rho = 0.2 and
# omega = 1.4 set by hand, a coupled nominal DS): leave's present values come from the iiwa's own
# limits (Proposition 1, `drake-contact reach leave`), which `reach` cannot yet compute for this arm.
modulation:
  normal_limits: null
  rho: 0.2
  omega: 1.4
  eta_bar: null   # omega fixed: this law's entry was designed by hand for Theorem 2
nominal:
  D: [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
  K: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, -6.0, 2.0]]
  target: [0.45, 0.0, 0.4]
duration: 12.0
