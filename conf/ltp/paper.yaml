# Local target points with the paper's Table 1 values (alpha, beta, l_c, l_r, d, 400, w1, w2).
# See docs/ltp.md for what each value does and for the choices the paper leaves open.
enabled: true
close_angle: 1.0471975511965976   # alpha = pi/3 rad
close_radius: 1.5                 # l_c m
far_angle: 0.5235987755982988     # beta = pi/6 rad
far_radius: 2.5                   # l_r m
gap_threshold: 1.5                # d m
gap_target: edge_midpoint         # the paper's gap point; opening: in the opening (docs/ltp.md)
opening_offset: 1.0               # m, the most an opening point lies from the gap's near edge
sector_stride: 10                 # beams (10 deg with 180 beams)
depth: 1.0                        # points at l_c / l_r on the bisector
capacity: 400
dedup_radius: 0.5                 # m
reach_radius: 0.5                 # m: visited
obstacle_clearance: 0.4           # m: removed when a return is this close
pull_back: false                  # true: new points that close move back towards the robot first
step_budget: 80                   # steps before a selected point counts as unreachable
freeze_steps: 0                   # > 0: unreachable too once the robot neither moved
freeze_distance: 0.1              #   freeze_distance m nor turned freeze_turn rad for that
freeze_turn: 0.5                  #   many steps while driving to it (not in the paper: off)
w1: 1.3
w2: 0.7
obstacle_penalty: 1.0             # P_o; the paper's literal value is -1 (see docs/ltp.md)
obstacle_radius: 1.0              # m
top_k: 10
direct_distance: 3.0              # m: the goal drives directly when this near and in sight
corridor: 0.3                     # m: half-width of the line of sight to the goal
near_distance: 0.0                # m: the goal drives when this near, in sight or not
switch_margin: 0.0                # keep the current LTP unless another is this much better
sight_clearance: 0.0              # > 0: drive to the best LTP whose straight line keeps this clearance (m)
sight_keep: false                 # with sight_clearance: the LTP in force stays while its line is clear
goal_over_human: true             # the goal, once near and in sight, ends a human LTP choice
engage: always                    # always (Algorithm 2) | stalled: only once the goal stops getting nearer
stall_steps: 50                   # steps without stall_progress m of new progress before LTPs engage
stall_progress: 0.2               # m
stall_release: true               # stalled: LTPs stop at the next new progress (false: stay on)
stall_goal_turn: 0.0              # > 0 (rad): steps turning towards a goal this far off the heading pause both stall counts (off)
still_steps: 0                    # > 0 (stalled): also stalled once the robot stayed within
still_distance: 0.1               #   still_distance m of one place for that many steps (off)
block_distance: 0.0               # > 0 m (stalled): also stalled while an obstacle lies that near on the straight way to the goal
turn_angle: 0.0                   # > 0 rad: turn in place towards an LTP this far off the heading
turn_stop: 0.3                    #   once the robot rested turn_steps steps, until within
turn_steps: 5                     #   turn_stop rad ahead (a rotate recovery; not in the paper: off)
turn_clearance: 0.0               # > 0 m (revealed map): no turn that brings a seen cell this near into view
goal_distance: euclidean          # d_g: euclidean (Eq. 8) | revealed: path length on the map the lidar revealed
map_size: 24.0                    # m: side of the revealed-map grid, centred on robot and goal at reset
map_resolution: 0.2               # m per cell
map_inflation: 0.2                # m: seen returns grown by this (one cell) before planning
map_replan_every: 5               # steps between path recomputations while LTPs may drive
