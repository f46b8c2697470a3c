# Scenario 1 (leave) on a rigid cylinder lying across the task under the iiwa 14: touch x^c on its
# near flank, slide over its top, depart at x^l on the far flank, the tool along the LOCAL normal.
#
# Layout. A rigid cylinder of radius 0.25 m, its axis along x through (0.55, 0, 0.05) m (the station
# makes it 0.6 m long, centred there: x in [0.25, 0.85] m, clear of the arm's base); its top line is
# at z = 0.3 m, where leave's table top is. The task runs along +y at x = 0.45 m, across the axis:
# the normal under the tool turns about x only (30 deg at the start, 25 deg at x^c and x^l, either
# side of vertical). Start [0.45, -0.3, 0.5] as in sphere.yaml (leave's start is out of reach with
# the tool along the local normal there), 0.29 m from the cylinder.
name: cylinder
station: iiwa
description: >-
  Scenario 1 on a rigid cylinder (radius 0.25 m) lying along x: the iiwa 14 holds its tool along
  the cylinder's local normal, approaches under leave's coupled nominal DS, the inelastic law brings
  the normal velocity to delta before the touch at x^c, the tool slides over the top toward
  2 x^l - x^c and departs at x^l; the nominal DS then lifts it away.
modulation:
  enabled: true
  # rho and omega from Proposition 1 with leave's normal limits (`drake-contact reach leave`: the
  # same arm over nearly the same workspace; `reach` checks planes only). The rest is leave's law
  # (leave.yaml says why): Eq 16 at every entry, the force row sized on the tool.
  normal_limits: [0.2144, 1.265]
  v: 0.01         # m/s, = -delta (Eq 16, ERRATA item 2)
  delta: -0.01    # m/s, as in leave (Table I)
  eta_bar: 0.01
  elastic: false
  tangential: attractor
  departure: latch
  approach_depth: 0.02
  contact_force: 0.5
  contact_detection: either
  anchor_at_touch: true
surface:
  shape: cylinder
  normal: [0.0, 0.0, 1.0]    # only fixes the dimension for a curved shape
  point: [0.55, 0.0, 0.05]   # a point of the axis: the middle of the station's 0.6 m cylinder
  axis: [1.0, 0.0, 0.0]
  radius: 0.25
nominal:
  # leave's coupled DS (see leave.yaml); x^t is 0.1 m above the cylinder's top line.
  # time_scale: the entry at Gamma = rho about as fast as leave's, below Proposition 1's vn_max.
  time_scale: 1.22
  D: [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
  K: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, -6.0, 2.0]]
  target: [0.45, 0.0, 0.4]
initial_position: [0.45, -0.3, 0.5]
# On the cylinder, 25 deg either side of its top line: axis point + 0.25 (0, -+sin 25, cos 25).
contact_point: [0.45, -0.10565456543517486, 0.2765769467591625]
leave_point: [0.45, 0.10565456543517486, 0.2765769467591625]
duration: 7.0   # s: the departure, then the nominal DS lifting the tool
seed: 0
plant:   # Drake's MultibodyPlantConfig
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: hydroelastic_with_fallback
  use_sampled_output_ports: true
gravity: [0.0, 0.0, -9.81]
contact:
  preset: elastic   # no dissipation: an unmodulated impact bounces
  # m: the rigid cylinder's hydroelastic mesh (and the tip's) at 5 mm, not 10: the facets of a
  # coarser mesh ripple the held force under the sliding tip.
  resolution_hint: 0.005
controller:
  period: 0.005   # 200 Hz, as on the paper's robot
  servo_bandwidth: 100.0
# The force row designed for this scenario's own tool tip and sensor (docs: theory, the force row).
force_design: {}
