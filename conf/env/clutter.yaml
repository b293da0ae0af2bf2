# Benchmark family 'clutter' (hmrl/envs/families.py; parameters and the reasons for them in
# docs/benchmark.md): the standard robot and sensor, scenarios from the family's generator,
# every goal checked reachable by a grid planner.
defaults:
  - standard
  - _self_

scenario:
  family: clutter
  difficulty: 0.5      # 0..1: where in each documented range the layouts are drawn
  clutter:               # hmrl.envs.family_config.ClutterConfig
    size: 12.0
    count: [20, 35]
    gap: 0.8
    box_size: [0.2, 0.6]
    cylinder_radius: [0.1, 0.3]
    min_distance: 6.0
