# @package _global_
# The TFC/CFC critic (Eq. 3) trained as written vs the public implementation's frozen
# W_Ts, W_Ta, b_Ta (docs/design-choices.md), for Basic-DRL and H-MCDM.
#   hmrl-train -m +ablation=critic_mode seed=0,1,2
hydra:
  sweeper:
    params:
      experiment: basic_drl_300k,hmcdm_300k
      model.critic_mode: trainable,reference_frozen
