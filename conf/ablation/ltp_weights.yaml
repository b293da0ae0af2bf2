# @package _global_
# Evaluation-time: the heuristic's weights w1 (robot -> point) and w2 (point -> goal), Eq. 6.
#   hmrl-eval -m +ablation=ltp_weights eval.checkpoint=docs/results/hmcdm_300k_seed0/actor.pt
hydra:
  sweeper:
    params:
      experiment: ltp_drl
      env: trap_field
      ltp.w1: 0.7,1.0,1.3
      ltp.w2: 0.7,1.0,1.3
