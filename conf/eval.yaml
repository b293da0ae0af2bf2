# hmrl-eval: the run config plus its own output folder (never the training run's).
defaults:
  - config
  - _self_

hydra:
  run:
    dir: outputs/eval/${name}_seed${seed}_${now:%Y%m%d-%H%M%S}
