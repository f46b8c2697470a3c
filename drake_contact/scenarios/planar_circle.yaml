# Fig. 2's DS and law on a curved surface: a circle of radius 0.3 m (in 2-D a sphere and a cylinder
# are both a circle). Gamma is the signed distance, q1 the local outward normal, rebuilt every tick.
name: planar_circle
station: planar
description: >-
  The planar tool touches a rigid circle (a cylinder seen along its axis) at x^c, 30 degrees
  left of its top, slides over it and departs at the top, x^l.
modulation:
  rho: 0.1
  sigma: 0.01
  omega: 10.0
  v: 0.01
  delta: -0.02
  # Sliding at ~1 m/s over a 0.3 m radius needs ~3 m/s^2 toward the centre; the servo's lag lets
  # the tool drift ~0.5 mm off the surface. Holding 1 mm of penetration keeps the contact loaded.
  contact_depth: 0.001
  # Beyond the paper: approach_depth 5 mm as on planar. No force row (contact_force 0): at 0.5 N it
  # loses the contact once in this 1 m/s slide over the circle (measured: 1 hop), where the held
  # 1 mm of penetration does not.
  approach_depth: 0.005
surface:
  shape: sphere
  normal: [0.0, 1.0]         # only fixes the dimension for a curved shape
  point: [0.0, -0.3]         # the centre
  radius: 0.3
nominal:
  D: [[1.0, 0.0], [40.0, 25.0]]
  K: [[1.0, 0.0], [0.0, 1.0]]
  target: [0.1, -0.2]
initial_position: [-0.6, 0.3]
contact_point: [-0.15, -0.04019237886466844]   # centre + 0.3 (-sin 30, cos 30)
leave_point: [0.0, 0.0]                        # the top
duration: 6.0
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
  servo_bandwidth: 100.0
