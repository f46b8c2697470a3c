# The paper's 2-D example (Fig. 2), with ERRATA item 5's omega = 10 (the paper prints its reciprocal).
name: planar
station: planar
description: >-
  Fig. 2: a point tool in the x-y plane approaches the surface y = 0 under a coupled nominal DS;
  the inelastic law (Theorem 2) brings the normal velocity into [delta, 0] before the touch at x^c,
  the tool slides toward 2 x^l - x^c and departs at x^l.
modulation:
  enabled: true
  rho: 0.1
  sigma: 0.01
  omega: 10.0
  v: 0.01
  delta: -0.02
  elastic: false
  tangential: attractor
  departure: latch
  # Beyond the paper (docs: theory): approach_depth 5 mm = 5 v/omega, so the touch is near delta in
  # bounded time; the preload held by the force row sized on the tool, as on the iiwa. After x^l
  # Fig. 2's nominal DS presses the tool back down (ERRATA item 5).
  approach_depth: 0.005
  contact_force: 0.5
surface:
  normal: [0.0, 1.0]
  point: [0.0, 0.0]
nominal:
  D: [[1.0, 0.0], [40.0, 25.0]]   # f = [[-1, 0], [-40, -25]] xdot - (x - x^t)
  K: [[1.0, 0.0], [0.0, 1.0]]
  target: [0.1, -0.2]             # x^t (ERRATA item 5: below the surface, as in the paper)
initial_position: [-0.6, 0.3]
contact_point: [-0.3, 0.0]
leave_point: [0.0, 0.0]
duration: 6.0
seed: 0
plant:   # Drake's MultibodyPlantConfig
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: hydroelastic_with_fallback
  use_sampled_output_ports: true
gravity: [0.0, -9.81, 0.0]
contact:
  preset: elastic
controller:
  period: 0.005
  servo_bandwidth: 100.0   # rad/s: a much stiffer servo pins the unmodulated tool down, no bounce
# The force row designed for this scenario's own tool tip and sensor (docs: theory, the force row).
force_design: {}
