# @package _global_
# Basic-DRL at the 10k / 30k budgets of issue 17, the reference of hmcdm_imitation_30k: the
# basic_drl_penalty_100k recipe (256/256, one update per env frame, 1k random frames, the
# pre-tanh penalty as in hmcdm_imitation_30k) over 30k frames
# with the same exploration as hmcdm_imitation_30k (std 0.3 -> 0.1 over the first 10k frames:
# at std 0.8 most of a 10k budget is spent driving at random; docs/results.md, "A 30k-frame
# recipe"), evaluated at 10k and 30k frames.
defaults:
  - basic_drl_penalty_100k
name: basic_drl_30k
algo:
  sigma_init: 0.3
  sigma_anneal_frames: 10000
train:
  total_frames: 30000
  eval_at_frames: [10000, 30000]
