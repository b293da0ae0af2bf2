name: drl_mixed_progress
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
    progress_weight: 5.0
    progress_distance: path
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
    family: mixed
    difficulty: 0.5
    check_solvable: false
    plan_clearance: 0.4
    maps_dir: null
    mix:
      procedural: 1.0
      cul_de_sac: 1.0
      rooms: 1.0
      office: 1.0
      clutter: 1.0
      maze: 1.0
  local_optimum:
    window: 50
    min_displacement: 0.2
  out_of_bounds_action: error
model:
  actor_widths:
  - 256
  - 256
  critic_widths:
  - 256
  - 256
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
  sigma_init: 0.8
  sigma_end: 0.1
  sigma_anneal_frames: 100000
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
  eval_every_frames: 100000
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
  torch_threads: 2
  max_episodes: 0
  min_start_goal_distance: 1.0
eval:
  epochs: 20
  episodes_per_epoch: 50
  num_robots: 25
  checkpoint: /work/main/outputs/mixprog/basic_drl_fast_mixed_progress_seed2/actor.pt
  out_dir: null
  with_human: false
  scripted: null
  first_scenario: 0
  torch_threads: 1
  trace: false
logger:
  backend: csv
  progress_bar: false
fusion:
  mode: none
  schedule: constant
  w_m: 0.5
  w_end: 0.9
  decay_frames: 200000
  near: 0.5
  far: 2.0
  alert_window: 30
human:
  operator: none
ltp:
  enabled: false
bench:
  families:
  - cul_de_sac
  - rooms
  - office
  - clutter
  - maze
  episodes: 200
  epochs: 4
  trajectories: 0
  label: drl_mixed_progress
