# @package _global_
# basic_drl_utd2_mirror_30k with the four updates per env frame and the LayerNorm critic of
# hmcdm_utd4_ln_mirror_30k: its reference, so that the comparison at 10k / 30k frames
# separates the operator from the recipe.
defaults:
  - basic_drl_utd2_mirror_30k
name: basic_drl_utd4_ln_mirror_30k
algo:
  utd_ratio: 4.0
model:
  critic_layer_norm: true
