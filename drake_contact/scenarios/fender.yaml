# Section IV, set-up 2 (Table I; ERRATA item 10): Scenario 1 (leave) on a bumpy metallic fender that
# the controller approximates by the plane through three motion-capture markers on it, the cause the
# paper names first for its errors (contact error 0.0 +- 0.02 m, leaving error 0.0 +- 6e-3 m,
# pre-contact 0.006 m/s, pre-transition 0.29 +- 0.02 m/s).
#
# The true surface (drake_contact.scenario.fender.FENDER, models/fender.obj, rigid hydroelastic): a panel of
# a cylinder of radius 2.5 m (a fender's crown, its axis along x: the crown line at
# y = 0.125 m, midway between x^c and x^l, z = 0.3 m where leave's table top is) with smooth bumps of
# 3 mm (wavelengths 0.2 m along x, 0.16 m along y; slopes up to 5.4 deg), 0.3 x 1.0 m. Over the
# task (x in [0.40, 0.50], y in [-0.05, 0.30]) the plane through the three markers below misses the
# panel by -3.7 to +8.8 mm (positive: the panel above the plane); toward the start's end the panel
# lies 37 mm below the plane (y = -0.35). These are the "about a centimetre" a plane through three points
# on a bumpy, crowned panel can miss by, the size of the paper's leaving error (6 mm) and a half of
# its contact error (20 mm).
#
# The markers (0.2 m apart across the task, the third 0.35 m along it, on the panel) are measured
# with 1 mm of Gaussian noise per coordinate (motion capture and the marker's seat on the panel),
# drawn per trial from the trial's seed; the law's plane is recomputed from them at load and
# written in `surface`. The tool is held along that plane's normal (the paper: "normal to the
# contact surface", the one it knows). x^c and x^l lie on the panel: the tool touches the real
# fender, the controller believes the plane, the analysis measures against the panel.
# Everything else is `leave` (layout, law, nominal DS, servo): see leave.yaml.
base: leave
name: fender
paper: table1_setup2_scenario1
description: >-
  Set-up 2 (Section IV): Scenario 1 on a bumpy, crowned fender (rigid mesh) that the law
  approximates by the plane through three noisy motion-capture markers on it; the analysis
  measures the touch, the slide and the lift-off against the real panel.
fender:
  point: [0.45, 0.125, 0.3]   # m: the panel's frame (its crown line's middle) in the world
  markers:                     # m, on the panel: (x, y, drake_contact.scenario.fender height there)
    - [0.35, -0.05, 0.2934339437895155]
    - [0.55, -0.05, 0.2934339437895155]
    - [0.45, 0.30, 0.2947478476188096]
  marker_noise: 0.001          # m, per coordinate (drawn from `seed`)
modulation:
  # Beyond the paper: CONTACT latches on the sensed force (0.1 N), i.e. on the real panel, which
  # lies 2.4-5.5 mm above the markers' plane where the tool meets it (the position latch never
  # fires there: no slide, no departure). Not "either": 37 mm below the plane toward the start the
  # position latch would fire in the air.
  contact_detection: force
contact_point: [0.45, 0.0, 0.29742160055970956]   # on the panel
leave_point: [0.45, 0.25, 0.2966327736747451]     # on the panel
surface:
  collision_geometry: box   # the fender model's own mesh (a half-space is for planes)
