# Benchmark family 'maze' (hmrl/envs/families.py; parameters and the reasons for them in
# docs/benchmark.md): the standard robot and sensor, scenarios from the family's generator,
# every goal checked reachable by a grid planner.
defaults:
  - standard
  - _self_

scenario:
  family: maze
  difficulty: 0.5      # 0..1: where in each documented range the layouts are drawn
  maze:               # hmrl.envs.family_config.MazeConfig
    size: 10.0
    cells: [4, 6]
    loops: 0.1
    path_distance: [8.0, 15.0]
