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
paper: table1_setup1_scenario1   # the paper's row of this task (scenario/paper.py)
station: iiwa
description: >-
  Scenario 1 (Fig. 1a): the iiwa 14 holds its tool normal to a table top, approaches under a coupled
  nominal DS, the inelastic law (Theorem 2) brings the normal velocity to delta before the touch at
  x^c, the tool slides toward 2 x^l - x^c and departs at x^l; the nominal DS then lifts it away.
modulation:
  enabled: true
  # delta as in the paper (Table I); v = -delta (Eq. 16, ERRATA item 2).
  sigma: 0.01
  # rho and omega from Proposition 1 (ERRATA item 1) with this arm's own limits along the normal
  # over the task's paths from the campaign's box, the tool held normal (`drake-contact reach
  # leave`, arm_limits.ArmNormalLimits, "held"): rho = 3 vn_max^2 / an_max = 0.109 m, omega =
  # an_max / (3 vn_max) = 1.97 1/s. The nominal DS below enters at 0.17-0.20 m/s < rho omega =
  # vn_max, so Eq 26 keeps a margin of >= 11 mm over the box (ideal).
  normal_limits: [0.2144, 1.265]
  v: 0.01
  delta: -0.01
  elastic: false
  tangential: attractor
  departure: latch
  # Beyond the paper (README "A contact that is held"). approach_depth: the band acts on the height
  # above a plane 20 mm below the table, about 4 v/omega: the ideal touch is at
  # |delta| D / (D + v/omega) = 0.80 |delta| for every entry that reaches delta (ideal_touch);
  # more depth gains < 0.3 s and brings the touch toward |delta|, which the servo's lag could then
  # exceed. contact_force: 0.5 N, the preload the arm holds within the 5 mm
  # lift-off target (it gives way ~5 mm/N across the slide). force_gain 0.6 m/s^2/N: a 6 % droop of
  # the held force (m* g ~ 18); force_damping 40 1/s damps the tip-on-arm contact mode (2 omega
  # rings at 4.5 Hz). departure_lead 0.065 s: after the switch the nominal DS lifts the preloaded
  # tip gently (0.08 m/s^2, from K's coupling), so it unloads and lifts off 60-70 ms later, at x^l (moving: 2.9 mm).
  approach_depth: 0.02
  contact_force: 0.5
  force_gain: 0.6
  force_damping: 40.0
  departure_lead: 0.065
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
  # f = -D xdot - K (x - x^t), our own design for this arm (README "The nominal DS"): tangentially
  # critically damped at 1.5 1/s, so the tool is over x^c before it touches; normally underdamped
  # (0.95 1/s, damping ratio 0.4) toward x^t 10 mm above x^c, so the unmodulated DS overshoots into
  # the table at ~0.17 m/s and bounces, while the modulated one enters the transition region at
  # 0.17-0.20 m/s over the campaign's starts, below Proposition 1's vn_max; the small coupling
  # -0.3 (y - y^t) lifts the tool after the departure at x^l (y - y^t = +0.25 m).
  # Peak tool speed 0.30 m/s, peak |f| 0.98 m/s^2 (ideal, over the campaign's box).
  D: [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.76]]
  K: [[2.25, 0.0, 0.0], [0.0, 2.25, 0.0], [0.0, -0.3, 0.9025]]
  target: [0.45, 0.0, 0.31]   # x^t: 10 mm above x^c
initial_position: [0.45, -0.35, 0.6]
# m, campaigns: starts drawn in initial_position +- this. On this placement the whole task is feasible
# from only 52 % of Table I's +-0.2/0.4/0.1 m box (`drake-contact reach`), so campaigns use +-5 cm along
# the table and +-2 cm in height (96 % feasible).
initial_position_range: [0.05, 0.05, 0.02]
contact_point: [0.45, 0.0, 0.3]
leave_point: [0.45, 0.25, 0.3]
duration: 8.5  # s: departure at ~6.1 s from the nominal start (by ~7 s from the campaign's), then the lift away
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
