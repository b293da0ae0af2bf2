# @package _global_
# hmcdm_100k with the actor's pre-tanh outputs penalised (algo.preactivation_penalty 1e-3, the
# value of SAC's reference code): does it stop the runs whose actor saturated at v = 0,
# |omega| = 1 and never moved again (docs/results.md, "Sample efficiency")?
defaults:
  - hmcdm_100k
name: hmcdm_penalty_100k
algo:
  preactivation_penalty: 1.0e-3
