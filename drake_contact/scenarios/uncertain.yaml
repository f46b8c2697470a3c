# Section IV-3 / Table II on the iiwa 14: Scenario 1 with an uncertain surface. The controller believes
# the table top is at z = 0.3 m (the `surface` block); the true top lies eta above it, drawn in
# campaigns uniformly in [0, eta_bar] with eta_bar = 0.15 m as in the paper (Proposition 4's premise
# 0 <= eta < q1^T x0; Table II reports eta = 0.06 +- 0.04). v and omega come from Eq. 16 with eta_bar
# and the entry state (xn0 = rho = 0.2 m, as in the paper's Table II, not leave's Proposition 1
# value, which is below eta_bar; vn0 = -0.162 m/s, measured on this scenario: the entry depends a
# little on omega through Eq 3's fade above the region, and -0.161 m/s is measured with the omega
# it gives): v = 0.01 m/s, omega = (delta - vn0) / (rho - eta_bar) = 3.04 1/s, so vn reaches
# delta by xn = eta_bar.
# With the paper's position latch the law never sees the contact (xn stays eta > 0), so x* stays x^c
# and the tool does not slide on to x^l (as in 28 of the paper's 30 trials): it presses where it
# touched. Here CONTACT latches on the sensed force instead (contact_detection: force, beyond the
# paper): the force row holds the preload on the true table, the tool slides to x^l and lifts off.
# Not "either": below the believed plane (eta < 0) the position latch would fire in the air; with
# the force latch and leave's 20 mm approach depth a table up to ~20 mm below it is reached.
# Everything else is `leave` (see leave.yaml for the layout, the nominal DS and the servo).
base: leave
name: uncertain
paper: table2
description: >-
  Table II: Scenario 1 with the table top eta above where the controller believes it; Proposition 4's
  v and omega bring the normal velocity to delta before the highest possible surface.
modulation:
  normal_limits: null     # rho as in the paper (Proposition 4 needs eta_bar < rho)
  rho: 0.2                # m
  # v and omega (leave's) are replaced at load by Eq. 16 from these two.
  eta_bar: 0.15           # m
  entry_velocity: -0.162  # m/s: vn when Gamma first reaches rho = 0.2, measured on this scenario
  contact_detection: force   # latch on the true table (0.1 N sensed), wherever eta puts it
initial_position_range: [0.05, 0.05, 0.0]   # m, campaigns (the arm's reach is tight: see leave.yaml)
surface_offset: 0.06                         # m, eta of a single run (Table II's mean)
surface_offset_range: [-0.15, 0.15]          # m, campaigns: eta in [-eta_bar, eta_bar] (issue 12 item 7)
duration: 20.0   # s: below eta_bar the tool creeps at about delta = 1 cm/s (up to 0.15 m)
