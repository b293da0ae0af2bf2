# @package _global_
# Basic-DRL, the time-to-policy recipe (issue 16; scripts/bench_train.py, docs/performance.md):
# the basic_drl_300k recipe with what the benchmark showed a 2-core machine needs.
# - 256/256 networks (the TD3 paper's and CleanRL's width; 400/300 before): training is
#   learner-bound, and a 24-dim state does not need more; 30 % more updates per second.
# - exploration std 0.8 -> 0.1 over 100k frames and 5k random frames (200k / 10k before):
#   success rose only once the std was low, so it gets there within the first minutes.
# - both cores for the one run (torch_threads 2).
defaults:
  - basic_drl_1h
  - override /train: budget_300k
name: basic_drl_fast
model:
  actor_widths: [256, 256]
  critic_widths: [256, 256]
algo:
  sigma_anneal_frames: 100000
  init_random_frames: 5000
train:
  torch_threads: 2
