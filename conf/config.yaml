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
  - experiment: basic_drl

name: ???            # set by the experiment
seed: 0
resume: false        # true: continue the run in hydra.run.dir from its last checkpoint
# Later components (H-MCDM fusion, LTP, human operators) get their groups with their issues;
# until then only "none" is accepted.
fusion: none
ltp: none
human: none

hydra:
  run:
    dir: outputs/${name}/seed${seed}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${name}_seed${seed}
  job:
    chdir: false
