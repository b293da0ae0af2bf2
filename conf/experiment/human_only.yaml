# @package _global_
# The paper's Human strategy: the operator drives alone (hmrl-eval experiment=human_only; no
# checkpoint: there is no machine policy).
defaults:
  - override /fusion: human_only
  - override /human: expert
name: human_only
