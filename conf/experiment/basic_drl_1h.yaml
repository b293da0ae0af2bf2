# @package _global_
# Basic-DRL as trained for docs/results.md: the 1-hour budget on a 2-core machine.
# Narrower networks (400/300), exploration std 0.8 -> 0.1 over 200k frames, 10k random frames,
# and training goals >= 1 m away (evaluation keeps the standard arena's 3 m).
defaults:
  - override /model: small
  - override /train: one_hour
name: basic_drl_1h
train:
  torch_threads: 2
  min_start_goal_distance: 1.0
algo:
  sigma_init: 0.8
  sigma_anneal_frames: 200000
  init_random_frames: 10000
