# @package _global_
# hmcdm_penalty_100k with the learner also imitating the human where the human was in control
# (algo.imitation_weight 0.4: behaviour cloning of a_h on the batch's human rows, scaled to |Q|
# as in TD3+BC, whose alpha 2.5 this is; not tuned). Issue 17: the fused actions reach the
# actor only through the critic, which knows little after 10k-30k frames; a direct term
# uses the ~20 % of the robot-steps in which the operator drove from the first update on.
defaults:
  - hmcdm_penalty_100k
name: hmcdm_imitation_100k
algo:
  imitation_weight: 0.4
