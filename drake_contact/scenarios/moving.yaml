# Section IV-2 on the iiwa 14: Scenario 1 while the surface moves, as when the fender was moved and
# re-oriented by hand. The table top rises 3 cm, shifts 3 cm in x and 4 cm along the slide and
# tilts 8 deg about x, smoothly from t = 1 s (peak at t = 1 + 1 / (2 * 0.06) = 9.3 s): the motion
# goes on while the tool approaches, touches and slides. The DS reads the surface pose and
# velocity every tick (through `sensing`: the true pose here; a delay and noise are fields) and x^c,
# x^l move with the surface: errors are measured in the moving surface's frame. Campaigns draw the
# translation's direction at random (same magnitude).
base: leave
name: moving
paper: null   # the paper's tables have no such task
description: >-
  Scenario 1 on a moving, tilting table top: the law follows the surface's pose every tick and acts
  on the tool's velocity relative to it.
surface_motion:
  translation: [0.03, 0.04, 0.03]   # m, peak
  tilt_deg: 8.0
  tilt_axis: [1.0, 0.0, 0.0]
  frequency: 0.06                   # Hz
  start: 1.0                        # s
  random_direction: true
sensing:
  delay: 0.0
  position_noise: 0.0
  angle_noise_deg: 0.0
  use_velocity: true
