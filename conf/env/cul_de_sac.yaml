# Benchmark family 'cul_de_sac' (hmrl/envs/families.py; parameters and the reasons for them in
# docs/benchmark.md): the standard robot and sensor, scenarios from the family's generator,
# every goal checked reachable by a grid planner.
defaults:
  - standard
  - _self_

scenario:
  family: cul_de_sac
  difficulty: 0.5      # 0..1: where in each documented range the layouts are drawn
  cul_de_sac:               # hmrl.envs.family_config.CulDeSacConfig
    size: 10.0
    depth: [2.0, 4.0]
    width: [2.6, 1.8]
    kinds: [u, v, double_u]
    goal_distance: [6.0, 10.0]
    goal_behind: 1.0
    num_distractors: 3
