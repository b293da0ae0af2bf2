# @package _global_
# Basic-DRL at small budgets (issue 17: success per env frame), the reference of hmcdm_100k and
# pvp_100k. The basic_drl_fast networks (256/256) with what a 100k-frame budget needs:
# - one gradient update per env frame (utd 1, as the human-in-the-loop baselines HACO / PVP and
#   off-policy benchmarks at small budgets): basic_drl_fast's success came with the number of
#   updates (80 % after 63-69k, docs/performance.md), and utd 0.25 gives only 25k in 100k frames;
# - 1k random frames (5k would be half of the first, 10k, budget);
# - exploration std 0.8 -> 0.1 over the first third of the budget (as basic_drl_fast: 100k of
#   300k). A pilot with 10k (a third of 30k) stood still at 0 % (docs/results.md).
# One torch thread: two runs share the 2 cores.
defaults:
  - basic_drl_fast
  - override /train: curve_100k
name: basic_drl_100k
algo:
  utd_ratio: 1.0
  init_random_frames: 1000
  sigma_anneal_frames: 33000
train:
  torch_threads: 1
