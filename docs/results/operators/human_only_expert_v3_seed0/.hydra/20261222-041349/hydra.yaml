hydra:
  run:
    dir: /work/main/outputs/operators_report/human_only_expert_v3_seed0
  sweep:
    dir: multirun/bench/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${name}${hmrl_suffix:${hydra.job.override_dirname}}_seed${seed}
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
    params: null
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
        format: '%(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    disable_existing_loggers: false
  env: {}
  mode: RUN
  searchpath: []
  callbacks:
    sweep_report:
      _target_: hmrl.cli.SweepReport
  output_subdir: .hydra/${now:%Y%m%d-%H%M%S}
  overrides:
    hydra:
    - hydra.run.dir=/work/main/outputs/operators_report/human_only_expert_v3_seed0
    - hydra.mode=RUN
    task:
    - experiment=human_only
    - human=expert_v3
    - bench.families=[standard,trap_field,cul_de_sac,rooms,office,clutter,maze]
    - bench.episodes=100
    - bench.epochs=2
    - bench.trajectories=0
    - seed=0
    - bench.label=human_only_expert_v3
  job:
    name: hmrl
    chdir: false
    override_dirname: human=expert_v3
    id: ???
    num: ???
    config_name: bench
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
        - eval.torch_threads
        - ablation
        - eval.epochs
        - eval.episodes_per_epoch
        - eval.num_robots
        - name
        - eval.scripted
        - bench.episodes
        - bench.epochs
        - bench.families
        - bench.trajectories
        - bench.label
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/exp2
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/exp2/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/main/outputs/operators_report/human_only_expert_v3_seed0
    choices:
      experiment: human_only
      ltp: none
      human: expert_v3
      fusion: human_only
      logger: csv
      eval: default
      train: default
      algo: td3
      model: paper
      env: standard
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: stdout
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: local
      hydra/output: default
  verbose: false
