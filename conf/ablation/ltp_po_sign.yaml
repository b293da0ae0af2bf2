# @package _global_
# Evaluation-time: the sign of the obstacle term P_o under argmin H (+1: penalise points near
# obstacles, our default; -1: the value printed in Table 1), with Table 1's weights.
#   hmrl-eval -m +ablation=ltp_po_sign eval.checkpoint=docs/results/hmcdm_300k_seed0/actor.pt
hydra:
  sweeper:
    params:
      experiment: ltp_drl
      env: trap_field
      ltp: paper
      ltp.obstacle_penalty: 1.0,-1.0
