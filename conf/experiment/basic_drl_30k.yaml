# @package _global_
# Basic-DRL at small budgets (issue 17: success per env frame), the reference of hmcdm_30k and
# pvp_30k. The basic_drl_fast networks (256/256) with what a 30k-frame budget needs:
# - one gradient update per env frame (utd 1, as the human-in-the-loop baselines HACO / PVP and
#   off-policy benchmarks at small budgets; utd 0.25 would give 7.5k updates in 30k frames, where
#   basic_drl_fast needed 60k+ updates for 80 %);
# - 1k random frames (5k would be half of the 10k budget);
# - exploration std 0.8 -> 0.1 over the first third of the budget (as basic_drl_fast: 100k of
#   300k).
defaults:
  - basic_drl_fast
  - override /train: curve_30k
name: basic_drl_30k
algo:
  utd_ratio: 1.0
  init_random_frames: 1000
  sigma_anneal_frames: 10000
