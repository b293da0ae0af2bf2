# A harder benchmark for the local-optimum problem: more and larger U-traps, longer L-walls,
# narrower gaps, and start and goal >= 5 m apart. (The standard arena is easy for a trained
# TD3 policy: 99 % success, see docs/results.md.)
defaults:
  - standard
  - _self_

scenario:
  num_u_traps: 3
  u_trap_width: 2.0
  u_trap_depth: 1.6
  num_l_walls: 2
  l_wall_length: 1.8
  num_boxes: 2
  num_cylinders: 2
  obstacle_gap: 0.7
  min_start_goal_distance: 5.0
  max_tries: 2000          # dense layouts need more attempts
