# @package _global_
# basic_drl_nstep_30k with the two updates per env frame of hmcdm_utd2_30k: its reference,
# so that the comparison at 10k / 30k frames separates the operator from the recipe.
defaults:
  - basic_drl_nstep_30k
name: basic_drl_utd2_30k
algo:
  utd_ratio: 2.0
