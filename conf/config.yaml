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

name: ???            # set by the experiment
seed: 0
resume: false        # true: continue the run in hydra.run.dir from its last checkpoint

hydra:
  run:
    dir: outputs/${name}/seed${seed}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${name}_seed${seed}
  # every invocation (first run, resumes) keeps its own record of config and overrides
  output_subdir: .hydra/${now:%Y%m%d-%H%M%S}
  job:
    name: hmrl
    chdir: false
