name: human_only
seed: 0
resume: false
env:
  robot:
    radius: 0.2
    v_max: 1.0
    w_max: 1.0
    dt: 0.1
    latency_steps: 1
  lidar:
    num_beams: 180
    fov: 3.141592653589793
    max_range: 10.0
    num_sectors: 20
    height: 0.2
    num_threads: 0
    cylinder_segments: 32
  noise:
    range_std: 0.1
    range_clip: 0.2
    action_std: 0.1
    action_clip: 0.2
  termination:
    goal_radius: 0.3
    collision_range: 0.35
    max_steps: 500
  reward:
    goal_reward: 100.0
    collision_reward: -100.0
    proximity_range: 1.0
    progress_weight: 0.0
    progress_distance: euclidean
    progress_clearance: 0.2
  scenario:
    map_file: null
    arena_size: 10.0
    wall_thickness: 0.15
    num_u_traps: 2
    u_trap_width: 1.6
    u_trap_depth: 1.2
    num_l_walls: 2
    l_wall_length: 1.5
    obstacle_thickness: 0.15
    num_boxes: 4
    box_size:
    - 0.3
    - 1.0
    num_cylinders: 3
    cylinder_radius:
    - 0.15
    - 0.4
    obstacle_gap: 0.8
    start_clearance: 0.6
    goal_clearance: 0.6
    min_start_goal_distance: 3.0
    max_tries: 200
    family: procedural
    difficulty: 0.5
    check_solvable: false
    plan_clearance: 0.4
    maps_dir: null
    mix: {}
  local_optimum:
    window: 50
    min_displacement: 0.2
  out_of_bounds_action: error
model:
  actor_widths:
  - 800
  - 600
  critic_widths:
  - 800
  - 600
  critic_mode: trainable
algo:
  gamma: 0.99
  tau: 0.005
  lr_actor: 0.001
  lr_critic: 0.001
  fused_adam: true
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
  loss_function: l2
  batch_size: 128
  utd_ratio: 0.25
  buffer_size: 1000000
  buffer_storage: tensor
  init_random_frames: 5000
  sigma_init: 1.0
  sigma_end: 0.1
  sigma_anneal_frames: 500000
  forced_turn_near_obstacles: false
  forced_turn_distance: 0.6
  forced_turn_probability: 0.15
  objective: td3
  reward_scale: 1.0
  proxy_value: 1.0
  human_batch_share: 0.5
  preactivation_penalty: 0.0
  imitation_weight: 0.0
  imitation_weight_end: null
  imitation_anneal_frames: 0
  imitation_anneal_start: 0
  n_steps: 1
train:
  num_robots: 16
  total_frames: 300000
  frames_per_batch: 256
  max_wall_minutes: 0
  log_every_frames: 5000
  eval_every_frames: 50000
  eval_episodes: 48
  eval_every_minutes: 0
  eval_at_frames: []
  eval_seed: null
  eval_first_scenario: 0
  stop_at_eval_success: 0
  init_from: null
  actor_freeze_frames: 0
  checkpoint_every_frames: 25000
  save_buffer: false
  torch_threads: 1
  max_episodes: 0
  min_start_goal_distance: null
eval:
  epochs: 20
  episodes_per_epoch: 50
  num_robots: 25
  checkpoint: null
  out_dir: null
  with_human: false
  scripted: null
  first_scenario: 0
  torch_threads: 1
  trace: false
logger:
  backend: csv
  progress_bar: true
fusion:
  mode: human_only
  schedule: constant
  w_m: 0.5
  w_end: 0.9
  decay_frames: 200000
  near: 0.5
  far: 2.0
  alert_window: 30
human:
  operator: simulated
  simulated:
    map: sensor
    resolution: 0.1
    inflation: 0.35
    lookahead: 0.8
    cruise_speed: 0.8
    reaction_steps: 2
    command_noise: 0.05
    bout_probability: 0.02
    bout_steps:
    - 20
    - 80
    alert_response: 0.8
    compensation: none
    replan_every: 10
    safety_distance: 0.7
    stop_distance: 0.45
    safety_median: 5
    stop_turn: away
    clearance_cost: 4.0
    comfort_distance: 1.0
    ltp_guidance: false
    ltp_decision_every: 10
    ltp_error_rate: 0.0
    ltp_when: always
    ltp_margin: 0.0
    ltp_sight: false
    ltp_rank: goal
    takeover_budget: 1.0
    lapse_probability: 0.0
    lapse_steps:
    - 5
    - 20
    budget_order: rotate
    doubt_quantile: 0.0
    doubt_signal: disagreement
    doubt_window: 5000
    doubt_warmup: 1000
    danger_distance: 0.0
    pursuit: sight
    pursuit_clearance: 0.4
    map_update: occupancy
    carve_range: 5.0
    join_distance: 0.0
    slow_clearance: 0.0
    carve_margin: 0.1
    squeeze_inflation: 0.25
    guard_steps: 0
    guard_margin: 0.0
    guard_speeds: 6
    guard_turns: 11
    guard_creep: 0.0
ltp:
  enabled: false
bench:
  families:
  - standard
  - trap_field
  - cul_de_sac
  - rooms
  - office
  - clutter
  - maze
  episodes: 100
  epochs: 2
  trajectories: 0
  label: human_only_expert_v3
