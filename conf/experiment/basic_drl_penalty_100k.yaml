# @package _global_
# basic_drl_100k with the actor's pre-tanh outputs penalised (as hmcdm_penalty_100k): the
# reference that hmcdm_penalty_100k and pvp_penalty_100k are compared with.
defaults:
  - basic_drl_100k
name: basic_drl_penalty_100k
algo:
  preactivation_penalty: 1.0e-3
