# Section IV, Scenario 1 (Fig. 1a) on the iiwa 14: touch x^c, slide, leave the table at x^l.
#
# Layout. The paper's Table I starts are around [-0.5, 0.0, 0.8] in its robot's base frame, its arm
# reaching along -x. Here the arm reaches forward along +x over a table top at z = 0.3 m (its
# 1.2 x 1.2 m top centred at x = 0.8 m, clear of the robot's base), and the task runs along +y at
# x = 0.45 m. With the tool held vertical the iiwa 14 reaches z = 0.6 m only close to its base
# axis (joint 6 is limited to 120 deg), so the start is 0.3 m above the table, just outside the
# transition region, about where the paper's starts are relative to their surface.
name: leave
paper: table1_setup1_scenario1   # the paper's row of this task (scenario/paper.py)
station: iiwa
description: >-
  Scenario 1 (Fig. 1a): the iiwa 14 holds its tool normal to a table top, approaches under a coupled
  nominal DS, the inelastic law (Theorem 2) brings the normal velocity to delta before the touch at
  x^c, the tool slides toward 2 x^l - x^c and departs at x^l; the nominal DS then lifts it away.
modulation:
  enabled: true
  sigma: 0.01
  # rho and omega from Proposition 1 (ERRATA item 1) with this arm's own limits along the normal
  # over the task's paths from the campaign's box, the tool held normal (`drake-contact reach leave`,
  # its "held" limits).
  normal_limits: [0.2144, 1.265]
  v: 0.01         # = -delta (Eq 16, ERRATA item 2)
  delta: -0.01    # m/s, as in Table I
  # Proposition 4 at every entry: omega is Eq 16's of the entry state, so vn reaches delta 10 mm
  # above the table whatever the entry speed (a slow entry is not braked high above the table), and
  # Objective 1 keeps that margin for the servo's lag; the arm's an_max caps it.
  eta_bar: 0.01
  elastic: false
  tangential: attractor
  departure: latch
  # Beyond the paper (docs: theory). approach_depth: below delta the band acts on the height above
  # a plane 20 mm below the table, a few v/omega, so the touch is near delta in bounded time.
  approach_depth: 0.02
  # contact_force: the preload held on the table by the force row, designed (force_design below)
  # for every tool tip, dissipation and sensor of that block, so the same loop holds 0.5 N or 5 N.
  contact_force: 0.5
  # CONTACT also latches on the sensed force, so a surface a little above the believed one is
  # still found; with the table where the law believes it the position latch fires first.
  contact_detection: either
  # The law, and the nominal's target, move onto the surface the touch found.
  anchor_at_touch: true
  # m/s: the wiping speed: the slide is long beside the time a soft tip takes to load.
  slide_speed: 0.1
# The force row's gains, filter, detection level, lift and lead are derived for these (docs:
# theory, the force row): tool tips from a compliant one to a nearly rigid one, elastic to strongly
# dissipative under Hunt-Crossley (Drake's lagged and similar), and up to SAP's damped relaxation
# on the softer two decades; a wrist sensor up to 0.1 N noisy and 10 ms late.
force_design:
  contacts:
    - {modulus: [1.0e7, 1.0e9], dissipation: [0.0, 50.0], relaxation_time: [0.0, 0.0]}
    - {modulus: [1.0e7, 1.0e8], dissipation: [0.0, 0.0], relaxation_time: [0.0, 0.1]}
  force_noise: 0.1
  force_delay: 0.01
surface:
  normal: [0.0, 0.0, 1.0]
  point: [0.8, 0.0, 0.3]   # the centre of the table top (the plane z = 0.3 m)
  # A rigid half-space in place of the box's top: the same contact, a faster plant step in
  # contact (`drake-contact bench station`).
  collision_geometry: halfspace
nominal:
  # f = -D xdot - K (x - x^t), our own design for this arm (docs: the nominal DS): tangentially
  # critically damped, so the tool is over x^c before it touches; normally underdamped toward x^t
  # 30 mm above x^c, so the unmodulated DS overshoots into the table and bounces, while the
  # modulated one enters the transition region below Proposition 1's vn_max; the small coupling
  # -0.3 (y - y^t) lifts the tool after the departure at x^l.
  D: [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.76]]
  K: [[2.25, 0.0, 0.0], [0.0, 2.25, 0.0], [0.0, -0.3, 0.9025]]
  # x^t: 30 mm above x^c, high enough that the overshoot of the free path after the departure
  # stays off the table (a target 10 mm above it brings the tool back down onto it)
  target: [0.45, 0.0, 0.33]
initial_position: [0.45, -0.35, 0.6]
# m, campaigns: starts drawn in initial_position +- this. On this placement the whole task is
# feasible from only part of Table I's box (`drake-contact reach`), so campaigns use a small box;
# table1_leave has Table I's, on a lower table.
initial_position_range: [0.05, 0.05, 0.02]
contact_point: [0.45, 0.0, 0.3]
leave_point: [0.45, 0.25, 0.3]
duration: 8.5  # s: the departure and the lift away from the campaign's slowest starts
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
  # rad/s: the joint velocity servo, Kd = 2 M_jj omega_s: a stiff servo, so the unmodulated impact
  # bounces (`drake-contact restitution`).
  servo_bandwidth: 100.0
