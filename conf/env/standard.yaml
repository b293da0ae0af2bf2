# The standard benchmark arena and robot (hmrl.envs.EnvConfig). Units: m, rad, s.
# Every key is validated by hmrl.config.from_dict: an unknown key or bad value fails by name.
robot:
  radius: 0.2          # disc radius used by the geometric contact check
  v_max: 1.0           # m/s   (paper: 1 m/s)
  w_max: 1.0           # rad/s (paper: 1 rad/s)
  dt: 0.1              # control period
  latency_steps: 1     # command delay t_w in control periods (0 = none)
lidar:
  num_beams: 180       # must be a multiple of num_sectors
  fov: 3.141592653589793
  max_range: 10.0
  num_sectors: 20
  height: 0.2
  num_threads: 0       # pybullet rayTestBatch threads, 0 = all cores
  cylinder_segments: 32
noise:                 # Table 1: N_i in [-0.2, 0.2], read as std 0.1 clipped at +-0.2
  range_std: 0.1
  range_clip: 0.2
  action_std: 0.1
  action_clip: 0.2
  stream: shared       # or episode: each evaluation scenario its own noise (exact pairing; docs/benchmark.md)
termination:
  goal_radius: 0.3     # delta_D
  collision_range: 0.35
  max_steps: 500
reward:                # Eqs. (4)-(5)
  goal_reward: 100.0
  collision_reward: -100.0
  proximity_range: 1.0
  progress_weight: 0.0   # not in the paper: + k (d_t - d_{t+1}) per step (hmrl.reward)
  progress_distance: euclidean   # or path: along the free space (true map, training signal)
  progress_clearance: 0.2        # m, path cells this far from every obstacle
scenario:
  map_file: null       # null = procedural arena; else a primitives or map_server YAML
  arena_size: 10.0
  wall_thickness: 0.15
  num_u_traps: 2
  u_trap_width: 1.6
  u_trap_depth: 1.2
  num_l_walls: 2
  l_wall_length: 1.5
  obstacle_thickness: 0.15
  num_boxes: 4
  box_size: [0.3, 1.0]
  num_cylinders: 3
  cylinder_radius: [0.15, 0.4]
  obstacle_gap: 0.8
  start_clearance: 0.6
  goal_clearance: 0.6
  min_start_goal_distance: 3.0
  max_tries: 200
  family: procedural   # or a benchmark family (conf/env/<family>.yaml), maps, mixed
  difficulty: 0.5      # benchmark families: 0..1 within each documented range
  check_solvable: false  # true: re-draw unless a grid planner reaches the goal (families: always)
  plan_clearance: 0.4  # m from obstacles for that planner (collision at 0.35 m + 0.05 margin)
  maps_dir: null       # family=maps: a folder of map files
  mix: {}              # family=mixed: {family: weight}
local_optimum:         # "stuck": displacement < 0.2 m over 50 consecutive steps
  window: 50
  min_displacement: 0.2
out_of_bounds_action: error   # or clip
