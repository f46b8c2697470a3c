# Table I, Scenario 2 at the paper's scale: `table1_leave`'s placement and law with a stop at x^s,
# starts from the paper's Scenario 2 box (+-0.1 x +-0.3 x +-0.1 m).
base: table1_leave
name: table1_stop
paper: table1_setup1_scenario2
description: >-
  Table I, Scenario 2 at the paper's scale: starts in a +-0.1 x +-0.3 x +-0.1 m box above a table
  top at z = 0.1 m; touch x^c, slide to the stop point x^s and stay there.
initial_position_range: [0.1, 0.3, 0.1]   # m: Table I's spread for Scenario 2
leave_point: null
stop_point: [0.5, 0.25, 0.1]
duration: 19.0   # s: the slowest start's touch and slide to x^s within the run
