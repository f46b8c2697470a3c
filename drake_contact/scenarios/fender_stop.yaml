# Section IV, set-up 2, Scenario 2 (Fig. 1b): the fender of `fender`, the tool slides to the stop
# point x^s on the panel and stays there, loaded. Starts from set-up 2's Scenario 2 box,
# [-0.5 +- 0.1, 0.0 +- 0.3, 0.8 +- 0.2] in the paper's frame: here [0.5, 0.0, 0.5] +- [0.1, 0.3, 0.2].
base: fender
name: fender_stop
paper: table1_setup2_scenario2
description: >-
  Set-up 2, Scenario 2: on the bumpy, crowned fender that the law approximates by the markers'
  plane, touch x^c, slide to the stop point x^s on the panel and stay there.
leave_point: null
stop_point: [0.5, 0.25, 0.0966327736747451]    # on the panel
initial_position: [0.5, 0.0, 0.5]
initial_position_range: [0.1, 0.3, 0.2]   # m: Table I, set-up 2, Scenario 2
duration: 30.0   # s: the slow touch, the slide to x^s and the hold there
