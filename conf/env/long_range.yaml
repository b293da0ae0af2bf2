# Long-distance tasks (where local optima bite): the standard arena, start and goal >= 6 m apart.
defaults:
  - standard
  - _self_

scenario:
  min_start_goal_distance: 6.0
