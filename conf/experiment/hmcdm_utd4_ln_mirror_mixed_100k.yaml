# @package _global_
# hmcdm_utd4_ln_mirror_30k (the sample-efficient recipe: expert operator at a 20 % takeover
# budget, four updates per frame, normalised critic, mirrored transitions) trained on the
# benchmark suite's mix of families (env=mixed: each episode from the procedural arena or one
# of the five families) for 100k frames instead of standard for 30k: whether an operator-led
# recipe that learns standard in 10k frames learns the families where the 300k-frame recipe
# learned in one seed of two (docs/results.md, "Trained on the mix of families"). Not tuned:
# the 30k recipe as it is, with the env and the budget changed.
defaults:
  - hmcdm_utd4_ln_mirror_30k
  - override /env: mixed
name: hmcdm_utd4_ln_mirror_mixed_100k
train:
  total_frames: 100000
  eval_at_frames: [10000, 30000, 100000]
