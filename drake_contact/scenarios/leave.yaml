# Section IV, Scenario 1 (Fig. 1a) on the iiwa 14: touch x^c, slide, leave the table at x^l.
#
# Layout. The paper's Table I starts are around [-0.5 +- 0.2, 0.0 +- 0.4, 0.8 +- 0.1] in its robot's
# base frame, its arm reaching along -x. Here the arm reaches forward along +x over a table top at
# z = 0.3 m (its 1.2 x 1.2 m top centred at x = 0.8 m, clear of the robot's base), and the task runs
# along +y at x = 0.45 m. With the tool held vertical the iiwa 14 reaches z = 0.6 m only within a
# radius of about 0.6 m of its base axis (joint 6 is limited to 120 deg), so the start
# [0.45, -0.35, 0.6] is 0.3 m above the table (0.1 m outside the transition region), about where the
# paper's starts are relative to their surface.
#
# Measured numbers (with and without the law): README, section "`leave` and `stop`" and "A contact that is held".
name: leave
station: iiwa
description: >-
  Scenario 1 (Fig. 1a): the iiwa 14 holds its tool normal to a table top, approaches under a coupled
  nominal DS, the inelastic law (Theorem 2) brings the normal velocity to delta before the touch at
  x^c, the tool slides toward 2 x^l - x^c and departs at x^l; the nominal DS then lifts it away.
modulation:
  enabled: true
  # delta and rho as in the paper (Table I); v = -delta (Eq. 16, ERRATA item 2).
  rho: 0.2
  sigma: 0.01
  # omega: condition (5) needs |vn0| / rho = 0.262 / 0.2 = 1.31 <= omega at the measured entry;
  # Proposition 1 (ERRATA item 1) with this arm's own normal limits over the task's path allows up
  # to 1.80 (`drake-contact reach leave`, arm_limits.ArmNormalLimits). A larger omega brings vn to
  # delta higher above the table and lengthens the approach at |delta|, so the smallest value that
  # keeps condition (5) with a margin is used.
  omega: 1.4
  v: 0.01
  delta: -0.01
  elastic: false
  tangential: attractor
  departure: latch
  # Beyond the paper (README "A contact that is held"). approach_depth: the band acts on the height
  # above a plane 20 mm below the table, about 2-3 v/omega: the ideal touch is at
  # |delta| D / (D + v/omega) = 0.74 |delta| (0.69 for omega = 1.11) for every entry that reaches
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
  normal: [0.0, 0.0, 1.0]
  point: [0.8, 0.0, 0.3]   # the centre of the table top (the plane z = 0.3 m)
  # A rigid half-space in place of the box's top: the same contact (logs identical to 1e-12), the
  # in-contact plant twice as fast (`drake-contact bench station`).
  collision_geometry: halfspace
nominal:
  # f = -8 xdot - K (x - x^t): coupled like the paper's [[400,0,0],[0,400,0],[4000,4000,400]] (the
  # normal row is driven by the tangential error), scaled to the arm's limits: peak tool speed
  # 0.32 m/s, peak |f| 2.5 m/s^2, joint 4 (the elbow) at 76 % of its 75 deg/s limit. While
  # y < y^t the -6 (y - y^t) term pulls the tool down, so the unmodulated DS hits the table although
  # its target is 0.1 m above it; after departure at x^l (y - y^t = +0.25 m) it pulls the tool up.
  D: [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
  K: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, -6.0, 2.0]]
  target: [0.45, 0.0, 0.4]   # x^t: 0.1 m above x^c
initial_position: [0.45, -0.35, 0.6]
# m, campaigns: starts drawn in initial_position +- this. On this placement the whole task is feasible
# from only 52 % of Table I's +-0.2/0.4/0.1 m box (`drake-contact reach`), so campaigns use +-5 cm along
# the table and +-2 cm in height (96 % feasible).
initial_position_range: [0.05, 0.05, 0.02]
contact_point: [0.45, 0.0, 0.3]
leave_point: [0.45, 0.25, 0.3]
duration: 12.0  # s: departure at ~8.6 s from the nominal start, later from the campaign's farther ones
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
  # rad/s: the joint velocity servo, Kd = 2 M_jj omega_s. The unmodulated impact bounces at 50, 100
  # and 200 (restitution ~0.6 at 100); the peak force grows with it (280, 320, 400 N).
  servo_bandwidth: 100.0
