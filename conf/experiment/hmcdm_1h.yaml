# @package _global_
# H-MCDM with the Basic-DRL recipe of basic_drl_1h (same networks, exploration and training
# goals), the simulated expert fused in at w_m = 0.5.
defaults:
  - basic_drl_1h
  - override /fusion: hmcdm
  - override /human: expert
name: hmcdm_1h
