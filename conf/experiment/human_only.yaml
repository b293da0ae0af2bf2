# @package _global_
# The paper's Human strategy: evaluate with eval.policy=none (the operator drives alone).
defaults:
  - override /fusion: human_only
  - override /human: expert
name: human_only
