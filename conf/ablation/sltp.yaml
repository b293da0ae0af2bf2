# @package _global_
# Evaluation-time: the SLTP extraction parameters of Table 1 around their values
# (l_c = 1.5 m close-range radius, d = 1.5 m gap threshold).
#   hmrl-eval -m +ablation=sltp eval.checkpoint=docs/results/hmcdm_300k_seed0/actor.pt
hydra:
  sweeper:
    params:
      experiment: ltp_drl
      env: trap_field
      ltp.close_radius: 1.0,1.5,2.0
      ltp.gap_threshold: 1.0,1.5,2.0
