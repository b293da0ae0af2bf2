# @package _global_
# hmcdm_300k (the suite's H-MCDM recipe) with the imitation term of hmcdm_imitation_100k
# (algo.imitation_weight 0.4, TD3+BC's alpha 2.5, not tuned): does cloning the operator where
# it drove give a stronger policy for the benchmark suite and for LTP-DRL on top of it?
defaults:
  - hmcdm_300k
name: hmcdm_imitation_300k
algo:
  imitation_weight: 0.4
