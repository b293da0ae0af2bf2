# Local parallel sweeps (the default): Hydra's joblib launcher, one process per job.
# Each training job uses train.torch_threads threads; keep n_jobs x threads <= cores.
defaults:
  - joblib
n_jobs: 2
