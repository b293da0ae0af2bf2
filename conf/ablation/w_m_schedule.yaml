# @package _global_
# How w_m evolves: constant 0.5 (paper), linear 0.5 -> 0.9, adaptive to obstacle distance.
#   hmrl-train -m +ablation=w_m_schedule seed=0,1,2
hydra:
  sweeper:
    params:
      experiment: hmcdm_300k
      fusion: hmcdm,linear,adaptive
