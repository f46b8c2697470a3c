# Fig. 2's law on a curved surface: a circle of radius 0.3 m (in 2-D a sphere and a cylinder are
# both a circle). Gamma is the signed distance, q1 the local outward normal, rebuilt every tick.
# Fig. 2's nominal DS cannot serve here: its target lies inside the circle (ERRATA item 5), so
# after the departure it drives the tool back into it. The nominal DS below is leave's design in
# the plane (tangentially critically damped, normally underdamped toward x^t 30 mm above x^c, a
# coupling that lifts the tool after x^l), which keeps the paper's assumption of a target above the
# surface; the law's parameters are Fig. 2's.
name: planar_circle
station: planar
paper: null   # the paper's tables have no such task
description: >-
  The planar tool touches a rigid circle (a cylinder seen along its axis) at x^c, 30 degrees
  left of its top, slides over it holding a preload and departs at the top, x^l.
modulation:
  rho: 0.1
  sigma: 0.01
  omega: 10.0
  v: 0.01
  delta: -0.02
  # Beyond the paper: the band's floor 5 mm below the surface, as on planar; the preload held by
  # the force row sized on the tool; CONTACT also latches on the sensed force.
  approach_depth: 0.005
  contact_force: 0.5
  contact_detection: either
  anchor_at_touch: true
  # m/s: the slide over the circle. Eq 6 at Fig. 2's omega starts the slide at omega |x^l - x^c|,
  # faster than the force row can hold on a surface that curves away under it (the force error
  # grows with the square of the speed).
  slide_speed: 0.2
surface:
  shape: sphere
  normal: [0.0, 1.0]         # only fixes the dimension for a curved shape
  point: [0.0, -0.3]         # the centre
  radius: 0.3
nominal:
  D: [[3.0, 0.0], [0.0, 0.76]]
  K: [[2.25, 0.0], [-0.3, 0.9025]]
  target: [-0.15, -0.01]     # x^t: 30 mm above x^c, outside the circle (as leave's, see leave.yaml)
initial_position: [-0.6, 0.3]
contact_point: [-0.15, -0.04019237886466844]   # centre + 0.3 (-sin 30, cos 30)
leave_point: [0.0, 0.0]                        # the top
duration: 8.0   # s: the departure at the top, then the lift away
plant:   # Drake's MultibodyPlantConfig
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: hydroelastic_with_fallback
  use_sampled_output_ports: true
gravity: [0.0, -9.81, 0.0]
contact:
  preset: elastic
  # m: the mesh of the tip and of the rigid circle. The circle is a polygon of edges about this
  # long: under a tool sliding at slide_speed its corners are bumps at the edge rate, which a
  # coarser mesh makes large enough to swing the held force (`drake-contact run planar_circle
  # --set contact.resolution_hint=0.01` shows them).
  resolution_hint: 0.0025
controller:
  period: 0.005
  servo_bandwidth: 100.0
# The force row designed for this scenario's own tool tip and sensor (docs: theory, the force row).
force_design: {}
