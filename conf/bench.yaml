# hmrl-bench: one system on every family of the benchmark suite (docs/benchmark.md).
# The system is chosen as for hmrl-eval: eval.checkpoint=... with experiment=basic_drl|hmcdm|
# ltp_drl|hmdrl, experiment=human_only, or eval.scripted=gap_follower.
defaults:
  - eval
  - _self_

bench:
  families: [standard, trap_field, cul_de_sac, rooms, office, clutter, maze]
  episodes: 200        # per family (the same evaluation scenarios for every system)
  epochs: 4            # the episodes split into epochs (per-epoch spread)
  trajectories: 3      # per family, drawn in the trajectory grid (0: no grid)
  label: null          # the system's name in the table (default: the experiment's name)

hydra:
  run:
    dir: outputs/bench/${name}_seed${seed}_${now:%Y%m%d-%H%M%S-%f}
  sweep:
    dir: multirun/bench/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${name}${hmrl_suffix:${hydra.job.override_dirname}}_seed${seed}
  job:
    config:
      override_dirname:   # eval.yaml's list plus the bench protocol keys (keep in step)
        exclude_keys: [seed, experiment, env, logger.progress_bar, hydra.sweep.dir,
                       eval.out_dir, eval.checkpoint, hydra/launcher, hydra.launcher.n_jobs,
                       train.torch_threads, eval.torch_threads, ablation, eval.epochs, eval.episodes_per_epoch,
                       eval.num_robots, name, eval.scripted, bench.episodes, bench.epochs,
                       bench.families,
                       bench.trajectories, bench.label]
