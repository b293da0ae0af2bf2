# Root config. Issue-by-issue this grows the groups of the ablation axes
# (model, algo, fusion, ltp, human, experiment, logger); today it holds the world.
defaults:
  - env: standard
  - _self_

seed: 0
num_robots: 1
