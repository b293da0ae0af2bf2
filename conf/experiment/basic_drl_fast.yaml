# @package _global_
# Basic-DRL, the time-to-policy recipe (issue 16, scripts/bench_train.py; docs/performance.md):
# the basic_drl_300k recipe with both cores for the one run.
defaults:
  - basic_drl_1h
  - override /train: budget_300k
name: basic_drl_fast
train:
  torch_threads: 2
