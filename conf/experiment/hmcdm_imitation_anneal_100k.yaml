# @package _global_
# hmcdm_imitation_30k carried on to 100k frames with its imitation weight handed over: 2.5
# held through 30k frames (the 30k recipe's start), then linearly to TD3+BC's 0.4 by 60k.
# Why: at a constant 2.5 the run reached 72 % at 30k but only 79 % at 100k, against 87 % for
# hmcdm_imitation_100k (weight 0.4 throughout): the strong weight holds the later policy near
# the operator's clone (docs/results.md, "A 30k-frame recipe"). One variant, set by that
# reasoning and run once on the reported seeds (not tuned).
defaults:
  - hmcdm_imitation_30k
name: hmcdm_imitation_anneal_100k
algo:
  imitation_weight_end: 0.4
  imitation_anneal_start: 30000
  imitation_anneal_frames: 30000
train:
  total_frames: 100000
  eval_at_frames: [10000, 30000, 60000, 100000]
