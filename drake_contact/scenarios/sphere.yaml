# Scenario 1 (leave) on a rigid sphere under the iiwa 14: touch x^c on the sphere's near flank, slide
# over its top, depart at x^l on the far flank; the tool is held along the LOCAL normal all the way.
#
# Layout. A rigid sphere of radius 0.3 m centred at (0.5, 0, 0) m: its top is at z = 0.3 m, where
# leave's table top is. The task runs along +y at x = 0.45 m, 5 cm off the centre, so the normal
# under the tool leans both about x (up to 31 deg at the start, 24 deg at x^c and x^l) and about
# y (10 deg): the tool's orientation follows a genuinely 3-D normal. The arm's reach is tight with a
# tilted tool (see leave.yaml): leave's start [0.45, -0.35, 0.6] is out of reach with the tool
# along the local normal there (31 deg from vertical, leaning toward +y), so the start is
# [0.45, -0.3, 0.5], 0.285 m from the sphere (0.085 m outside the transition region).
#
# Gamma is the distance to the sphere and q1 the local outward normal, rebuilt every tick; the
# normal law compensates the turning of the normal (law.CurvedSurface.normal_rate). The
# tangential attractor pulls toward 2 x^l - x^c, which lies in the plane of the sphere's centre,
# x^c and x^l: the slide follows the great circle through x^c and x^l.
name: sphere
station: iiwa
description: >-
  Scenario 1 on a rigid sphere (radius 0.3 m): the iiwa 14 holds its tool along the sphere's local
  normal, approaches under leave's coupled nominal DS, the inelastic law brings the normal velocity
  to delta before the touch at x^c, the tool slides over the top toward 2 x^l - x^c and departs at
  x^l; the nominal DS then lifts it away.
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
  shape: sphere
  normal: [0.0, 0.0, 1.0]   # only fixes the dimension for a curved shape
  point: [0.5, 0.0, 0.0]    # the centre
  radius: 0.3
nominal:
  # leave's coupled DS (see leave.yaml): -6 (y - y^t) pulls the tool down while y < y^t, so M = I
  # hits the sphere; x^t is 0.1 m above the sphere's top.
  # time_scale: the entry at Gamma = rho about as fast as leave's, below Proposition 1's vn_max.
  time_scale: 1.15
  D: [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
  K: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, -6.0, 2.0]]
  target: [0.45, 0.0, 0.4]
initial_position: [0.45, -0.3, 0.5]
# On the sphere: centre + (-0.05, -+0.12, sqrt(0.3^2 - 0.05^2 - 0.12^2)).
contact_point: [0.45, -0.12, 0.27037011669191546]
leave_point: [0.45, 0.12, 0.27037011669191546]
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
controller:
  period: 0.005   # 200 Hz, as on the paper's robot
  servo_bandwidth: 100.0
# The force row designed for this scenario's own tool tip and sensor (docs: theory, the force row).
force_design: {}
