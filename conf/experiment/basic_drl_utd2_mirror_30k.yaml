# @package _global_
# basic_drl_utd2_30k with the mirror augmentation of hmcdm_utd2_mirror_30k: its reference,
# so that the comparison at 10k / 30k frames separates the operator from the recipe.
defaults:
  - basic_drl_utd2_30k
name: basic_drl_utd2_mirror_30k
algo:
  mirror_probability: 0.5
