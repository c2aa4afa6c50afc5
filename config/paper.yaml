# The paper's scenario (Hamed, Hamlich et al., Tables 1-2): a 20 x 20 workspace, four
# robots (one antagonist), six obstacles of radius 0.7, the prey starting at (9, 11.5).
# The algorithm's parameters are not given in the paper: every section below may be left
# out, and then takes the defaults documented in docs/parameters.md (its scenario table).
workspace: {x_min: 0.0, x_max: 20.0, y_min: 0.0, y_max: 20.0}
target: {start: [9.0, 11.5], max_step: 1.0}
robots:
  - {name: robot_1, start: [17.0606, 12.4411]}
  - {name: robot_2, start: [7.0190, 10.2650]}
  - {name: robot_3, start: [8.0362, 1.5193]}
  - {name: robot_4, start: [4.7983, 2.4664]}
obstacles:
  - {center: [10.0, 10.0], radius: 0.7}
  - {center: [8.0, 12.0], radius: 0.7}
  - {center: [7.0, 9.0], radius: 0.7}
  - {center: [8.0, 14.0], radius: 0.7}
  - {center: [15.0, 14.0], radius: 0.7}
  - {center: [11.0, 14.0], radius: 0.7}
seed: 0
max_iterations: 200
