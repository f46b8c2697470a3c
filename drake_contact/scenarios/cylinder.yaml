# Scenario 1 (leave) on a rigid cylinder lying across the task under the iiwa 14: touch x^c on its
# near flank, slide over its top, depart at x^l on the far flank, the tool along the LOCAL normal.
#
# Layout. A rigid cylinder of radius 0.25 m, its axis along x through (0.55, 0, 0.05) m (the station
# makes it 0.6 m long, centred there: x in [0.25, 0.85] m, clear of the arm's base); its top line is
# at z = 0.3 m, where leave's table top is. The task runs along +y at x = 0.45 m, across the axis:
# the normal under the tool turns about x only (30 deg at the start, 25 deg at x^c and x^l, either
# side of vertical). Start [0.45, -0.3, 0.5] as in sphere.yaml (leave's start is out of reach with
# the tool along the local normal there), 0.29 m from the cylinder.
#
# Measured numbers (with and without the law): README, section "Baselines, tilted and curved surfaces" and "A contact that is held".
name: cylinder
station: iiwa
description: >-
  Scenario 1 on a rigid cylinder (radius 0.25 m) lying along x: the iiwa 14 holds its tool along
  the cylinder's local normal, approaches under leave's coupled nominal DS, the inelastic law brings
  the normal velocity to delta before the touch at x^c, the tool slides over the top toward
  2 x^l - x^c and departs at x^l; the nominal DS then lifts it away.
modulation:
  enabled: true
  # rho and omega from Proposition 1 with leave's normal limits (`drake-contact reach leave`: the same
  # arm over nearly the same workspace; `reach` checks planes only): rho = 0.109 m, omega = 1.97 1/s.
  # The nominal DS's time scale below makes the entry ~0.194 m/s, just below rho omega = 0.214 m/s.
  normal_limits: [0.2144, 1.265]
  v: 0.01         # m/s, = -delta (Eq. 16, ERRATA item 2)
  delta: -0.01    # m/s, as in leave (Table I)
  elastic: false
  tangential: attractor
  departure: latch
  # Beyond the paper (README "A contact that is held"). approach_depth: the band acts on the height
  # above a plane 20 mm below the table, about 2-3 v/omega: the ideal touch is at
  # |delta| D / (D + v/omega) = 0.80 |delta| (omega = 1.97) for every entry that reaches
  # delta (ideal_touch); more depth gains < 0.3 s and brings the touch toward |delta|, which the
  # servo's lag could then exceed. contact_force: 0.5 N, the preload the arm holds within the 5 mm
  # lift-off target (it gives way ~5 mm/N across the slide). force_gain 0.6 m/s^2/N: a 6 % droop of
  # the held force (m* g ~ 18); force_damping 40 1/s damps the tip-on-arm contact mode (2 omega
  # rings at 4.5 Hz). departure_lead 0.02 s: the preloaded tip unloads and lifts 15-20 ms after
  # the switch, so it lifts off at x^l.
  approach_depth: 0.02
  contact_force: 0.5
  force_gain: 0.6
  force_damping: 40.0
  departure_lead: 0.02
  # contact_detection "either" (beyond the paper): CONTACT also latches when the sensed normal
  # force reaches 0.1 N (5 sigma of a 0.02 N sensor; measured 22-30 ms after the touch), so a
  # surface a little above the believed one is still found; with the surface known exactly the
  # position latch fires first, at the touch, as in the paper (leave's numbers are unchanged).
  contact_detection: either
  contact_detection_force: 0.1
surface:
  shape: cylinder
  normal: [0.0, 0.0, 1.0]    # only fixes the dimension for a curved shape
  point: [0.55, 0.0, 0.05]   # a point of the axis: the middle of the station's 0.6 m cylinder
  axis: [1.0, 0.0, 0.0]
  radius: 0.25
nominal:
  # leave's coupled DS (see leave.yaml); x^t is 0.1 m above the cylinder's top line.
  # time_scale 1.22: the entry at Gamma = rho at ~0.194 m/s, as leave's (Eq 26 margin ~15 mm).
  time_scale: 1.22
  D: [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
  K: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, -6.0, 2.0]]
  target: [0.45, 0.0, 0.4]
initial_position: [0.45, -0.3, 0.5]
# On the cylinder, 25 deg either side of its top line: axis point + 0.25 (0, -+sin 25, cos 25).
contact_point: [0.45, -0.10565456543517486, 0.2765769467591625]
leave_point: [0.45, 0.10565456543517486, 0.2765769467591625]
duration: 7.0   # s: departure at ~5.2 s, then the nominal DS lifting the tool
seed: 0
plant:   # Drake's MultibodyPlantConfig
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: hydroelastic_with_fallback
  use_sampled_output_ports: true
gravity: [0.0, 0.0, -9.81]
contact:
  preset: elastic   # no dissipation: an unmodulated impact bounces
  # m: the rigid cylinder's hydroelastic mesh (and the tip's) at 5 mm, not 10: at 1 cm its facets
  # ripple the held force under the sliding tip by -28 % / +24 % of contact_force; at 5 mm the
  # held force stays within -13 % / +2 % (README, "A contact that is held").
  resolution_hint: 0.005
controller:
  period: 0.005   # 200 Hz, as on the paper's robot
  servo_bandwidth: 100.0
