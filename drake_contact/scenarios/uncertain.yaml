# Section IV-3 / Table II on the iiwa 14: Scenario 1 with an uncertain surface. The controller
# believes the table top is at z = 0.3 m (the `surface` block); the true top lies eta above it (or
# below, eta < 0), drawn in campaigns uniformly in [-eta_bar, eta_bar] with eta_bar = 0.15 m as in
# the paper (the proof of Proposition 4 ends "for all eta in [-eta_bar, eta_bar]").
# rho = 0.2 m as in Table II (Proposition 4 needs eta_bar < rho). Eq 16 at every entry brings vn to
# delta eta_bar above the believed plane, the highest the table can be; from there the band carries
# the tool down at about delta until it touches the true table, wherever it lies down to -eta_bar:
# the approach depth puts the band's floor 20 mm below the lowest possible table. The time this
# takes is physics: the distance left at no more than |delta| (law.touch_time_bound).
# With the paper's position latch the law never sees the contact when eta > 0 (28 of the paper's 30
# trials did not slide). Here CONTACT latches on the sensed force (beyond the paper), not "either"
# (below the believed plane the position latch would fire in the air), and the law anchors its task
# on the surface the touch found, so the tool slides to x^l along the true table and leaves it.
# Everything else is `leave` (see leave.yaml for the layout, the nominal DS and the servo).
base: leave
name: uncertain
paper: table2
description: >-
  Table II: Scenario 1 with the table top eta above or below where the controller believes it;
  Proposition 4's omega brings the normal velocity to delta before the highest possible surface,
  and the band carries the tool down to the true one.
modulation:
  normal_limits: null     # rho as in the paper (Proposition 4 needs eta_bar < rho)
  rho: 0.2                # m
  omega: 1.97             # 1/s, leave's Proposition 1 value: the band's and Eq 24's before an entry
  eta_bar: 0.15           # m
  approach_depth: 0.17    # m: eta_bar and 20 mm, so a table down to -eta_bar is reached near delta
  contact_detection: force   # latch on the true table (0.1 N sensed), wherever eta puts it
initial_position_range: [0.05, 0.05, 0.0]   # m, campaigns (the arm's reach is tight: see leave.yaml)
surface_offset: 0.06                         # m, eta of a single run (Table II's mean)
surface_offset_range: [-0.15, 0.15]          # m, campaigns: eta in [-eta_bar, eta_bar]
duration: 45.0   # s: a table eta_bar below the believed one is reached after ~2 eta_bar / |delta|
# The force row designed for this scenario's own tool tip and sensor (not leave's range): the
# touch of a table found by force alone is as fast as the approach's band allows.
force_design:
  contacts: null
  force_noise: null
  force_delay: null
