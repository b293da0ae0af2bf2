# hmrl-eval: the run config plus its own output folders (never the training run's).
defaults:
  - config
  - _self_

hydra:
  run:
    dir: outputs/eval/${name}_seed${seed}_${now:%Y%m%d-%H%M%S-%f}   # microseconds: two at once stay apart
  sweep:
    dir: multirun/eval/${now:%Y-%m-%d_%H-%M-%S}
    # <variant>_seed<k>/eval_<arena>/: the layout scripts/report.py reads
    subdir: ${name}${hmrl_suffix:${hydra.job.override_dirname}}_seed${seed}/eval_${hydra:runtime.choices.env}
  job:
    config:
      override_dirname:   # config.yaml's list plus env and the protocol size (keep in step)
        exclude_keys: [seed, experiment, env, logger.progress_bar, hydra.sweep.dir,
                       eval.out_dir, eval.checkpoint, hydra/launcher, hydra.launcher.n_jobs,
                       train.torch_threads, eval.torch_threads, ablation, eval.epochs, eval.episodes_per_epoch,
                       eval.num_robots]
