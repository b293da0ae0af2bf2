# @package _global_
# pvp_100k with the actor's pre-tanh outputs penalised (as hmcdm_penalty_100k).
defaults:
  - pvp_100k
name: pvp_penalty_100k
algo:
  preactivation_penalty: 1.0e-3
