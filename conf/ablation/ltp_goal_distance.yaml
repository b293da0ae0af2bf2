# @package _global_
# Evaluation-time: d_g of Eq. 8 as the straight line (the paper) or as the path length on the
# map the robot's lidar revealed (ltp=tuned's choice, docs/results.md "d_g along the revealed
# map"), in two suite families where the difference shows.
#   hmrl-eval -m +ablation=ltp_goal_distance eval.checkpoint=docs/results/hmcdm_300k_seed0/actor.pt
hydra:
  sweeper:
    params:
      experiment: ltp_drl
      env: cul_de_sac,rooms
      ltp.goal_distance: euclidean,revealed
