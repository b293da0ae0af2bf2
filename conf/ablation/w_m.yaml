# @package _global_
# H-MCDM's fusion weight w_m (paper: 0.5), everything else as hmcdm_300k.
#   hmrl-train -m +ablation=w_m seed=0,1,2
hydra:
  sweeper:
    params:
      experiment: hmcdm_300k
      fusion.w_m: 0.25,0.5,0.75
