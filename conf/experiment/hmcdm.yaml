# @package _global_
# H-MCDM (paper Sec. 3.1): TD3 trained with a human fused in at w_m = 0.5.
defaults:
  - override /fusion: hmcdm
  - override /human: expert
name: hmcdm
