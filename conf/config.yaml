# hmrl root config: one group per ablation axis; an experiment (last) sets what differs.
# Validated by hmrl.training.RunConfig: an unknown key or bad value fails by name.
defaults:
  - _self_
  - env: standard
  - model: paper
  - algo: td3
  - train: default
  - eval: default
  - logger: csv
  - fusion: none
  - human: none
  - ltp: none
  - experiment: basic_drl
  - override hydra/launcher: local
  - override hydra/job_logging: stdout   # no empty hmrl.log per run

name: ???            # set by the experiment
seed: 0
resume: false        # true: continue the run in hydra.run.dir from its last checkpoint

hydra:
  run:
    dir: outputs/${name}/seed${seed}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    # one folder per job: <name>[_<other overrides>]_seed<k> (report.py groups by the part
    # before _seed, so seeds of one variant aggregate and variants stay apart)
    subdir: ${name}${hmrl_suffix:${hydra.job.override_dirname}}_seed${seed}
  # every invocation (first run, resumes) keeps its own record of config and overrides
  output_subdir: .hydra/${now:%Y%m%d-%H%M%S}
  job:
    name: hmrl
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [seed, experiment, logger.progress_bar, hydra.sweep.dir, eval.out_dir,
                       eval.checkpoint, hydra/launcher, hydra.launcher.n_jobs,
                       train.torch_threads, ablation]
  callbacks:
    # at the end of a multirun: which jobs failed and why (sweep_report.json in the sweep dir)
    sweep_report:
      _target_: hmrl.cli.SweepReport
