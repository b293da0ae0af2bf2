hydra:
  run:
    dir: outputs/eval/${name}_seed${seed}_${now:%Y%m%d-%H%M%S}
  sweep:
    dir: docs/results/ablations/ltp_po_sign_on_hmcdm_300k_seed1
    subdir: ${name}${hmrl_suffix:${hydra.job.override_dirname}}_seed${seed}/eval_${hydra:runtime.choices.env}
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: null
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      experiment: ltp_drl
      env: trap_field
      ltp: paper
      ltp.obstacle_penalty: 1.0,-1.0
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks:
    sweep_report:
      _target_: hmrl.cli.SweepReport
  output_subdir: .hydra/${now:%Y%m%d-%H%M%S}
  overrides:
    hydra:
    - hydra.sweep.dir=docs/results/ablations/ltp_po_sign_on_hmcdm_300k_seed1
    - hydra.mode=MULTIRUN
    task:
    - +ablation=ltp_po_sign
    - eval.checkpoint=docs/results/hmcdm_300k_seed1/actor.pt
    - logger.progress_bar=false
  job:
    name: hmrl
    chdir: false
    override_dirname: ''
    id: ???
    num: ???
    config_name: eval
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - seed
        - experiment
        - env
        - logger.progress_bar
        - hydra.sweep.dir
        - eval.out_dir
        - eval.checkpoint
        - hydra/launcher
        - hydra.launcher.n_jobs
        - train.torch_threads
        - ablation
        - eval.epochs
        - eval.episodes_per_epoch
        - eval.num_robots
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/main/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      ablation: ltp_po_sign
      experiment: basic_drl
      ltp: none
      human: none
      fusion: none
      logger: csv
      eval: default
      train: default
      algo: td3
      model: paper
      env: standard
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: local
      hydra/output: default
  verbose: false
name: basic_drl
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
train:
  num_robots: 16
  total_frames: 300000
  frames_per_batch: 256
  max_wall_minutes: 0
  log_every_frames: 5000
  eval_every_frames: 50000
  eval_episodes: 48
  checkpoint_every_frames: 25000
  save_buffer: false
  torch_threads: 1
  max_episodes: 0
  min_start_goal_distance: null
eval:
  epochs: 20
  episodes_per_epoch: 50
  num_robots: 25
  checkpoint: docs/results/hmcdm_300k_seed1/actor.pt
  out_dir: null
  with_human: false
  scripted: null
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
