# Benchmark family 'office' (hmrl/envs/families.py; parameters and the reasons for them in
# docs/benchmark.md): the standard robot and sensor, scenarios from the family's generator,
# every goal checked reachable by a grid planner.
defaults:
  - standard
  - _self_

scenario:
  family: office
  difficulty: 0.5      # 0..1: where in each documented range the layouts are drawn
  office:               # hmrl.envs.family_config.OfficeConfig
    length: 14.0
    depth: 10.0
    corridor_width: [2.2, 1.6]
    office_width: [4.0, 2.6]
    door_width: [1.1, 0.9]
    furniture: [1, 3]
    resolution: 0.05
