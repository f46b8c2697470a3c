# Section IV, set-up 2 (Table I; ERRATA item 10): Scenario 1 (leave) on a bumpy metallic fender that
# the controller approximates by the plane through three motion-capture markers on it, the cause
# the paper names first for its errors.
#
# The true surface (drake_contact.scenario.fender.FENDER, models/fender.obj, rigid hydroelastic): a
# panel of a cylinder of radius 2.5 m (a fender's crown, its axis along x: the crown line midway
# between x^c and x^l) with smooth bumps of 3 mm, 0.3 x 1.0 m. The plane through the three markers
# misses the panel by millimetres over the task and by centimetres toward the start's end: what a
# plane through three points on a bumpy, crowned panel can miss by.
#
# The markers (0.2 m apart across the task, the third 0.35 m along it, on the panel) are measured
# with 1 mm of Gaussian noise per coordinate, drawn per trial from the trial's seed; the law's plane
# is recomputed from them at load and written in `surface`. The tool is held along that plane's
# normal (the paper: "normal to the contact surface", the one it knows). x^c and x^l lie on the
# panel: the tool touches the real fender, the controller believes the plane, the analysis measures
# against the panel.
#
# Placement: table1_leave's (the panel's crown at z = 0.1 m, the task along +y at x = 0.5 m), so the
# arm reaches set-up 2's start box, [-0.5 +- 0.1, -0.2 +- 0.3, 0.8 +- 0.2] in the paper's frame:
# here [0.5, -0.2, 0.5] +- [0.1, 0.3, 0.2] (`drake-contact reach fender`), its feasible part drawn.
base: table1_leave
name: fender
paper: table1_setup2_scenario1
description: >-
  Set-up 2 (Section IV): Scenario 1 on a bumpy, crowned fender (rigid mesh) that the law
  approximates by the plane through three noisy motion-capture markers on it; the analysis
  measures the touch, the slide and the lift-off against the real panel.
fender:
  point: [0.5, 0.125, 0.1]    # m: the panel's frame (its crown line's middle) in the world
  markers:                     # m, on the panel: (x, y, drake_contact.scenario.fender height there)
    - [0.40, -0.05, 0.0934339437895155]
    - [0.60, -0.05, 0.0934339437895155]
    - [0.50, 0.30, 0.0947478476188096]
  marker_noise: 0.001          # m, per coordinate (drawn from `seed`)
modulation:
  # m/s: the band's bound (and v = -delta, Eq 16). The panel is found by force alone, at a touch
  # speed the design keeps within peak_ratio contact_force (`drake-contact design fender` prints
  # the fastest such touch), also on the stiffest, most damped tool of the robustness grid, the
  # slowest (`... --set contact.hydroelastic_modulus=1e9 --set contact.preset=damped`).
  delta: -0.0007
  v: 0.0007
  # Beyond the paper: CONTACT latches on the sensed force, i.e. on the real panel, which lies a
  # few mm above the markers' plane where the tool meets it (the position latch would not fire
  # there). Not "either": below the plane toward the start the position latch would fire in the air.
  contact_detection: force
  # m/s: the wiping speed. The panel rises and falls under the tool, unknown to the law: the row
  # follows it at its own loop's rate, so the error it leaves grows with this speed.
  slide_speed: 0.04
# The force row designed for the fender's own tool tip and contact (contacts: null) and leave's
# sensor: a row for leave's whole range of tips is as slow as its stiffest tip allows, too slow
# to follow the panel under the wipe (`drake-contact robustness fender` designs each cell for
# the contact it meets).
force_design:
  contacts: null
nominal:
  # x^t 50 mm above the markers' plane, 10 mm higher than table1_leave's: the departed tool's
  # way back passes over the panel's crown, which stands above that plane.
  target: [0.5, 0.0, 0.15]
contact_point: [0.5, 0.0, 0.09742160055970956]   # on the panel
leave_point: [0.5, 0.25, 0.0966327736747451]     # on the panel
surface:
  collision_geometry: box   # the fender model's own mesh (a half-space is for planes)
initial_position: [0.5, -0.2, 0.5]
initial_position_range: [0.1, 0.3, 0.2]   # m: Table I, set-up 2, Scenario 1
initial_position_draw: feasible
duration: 30.0   # s: the slow touch (delta), the wipe and the lift-off
