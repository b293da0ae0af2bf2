# @package _global_
# basic_drl_fast trained on the benchmark suite's mix of families (env=mixed: each episode from
# the procedural arena or one of the five families), with the paper's reward: the control of
# basic_drl_fast_mixed_progress (docs/results.md, "Training on the families").
defaults:
  - basic_drl_fast
  - override /env: mixed
name: basic_drl_fast_mixed
