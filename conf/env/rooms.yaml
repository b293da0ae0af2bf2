# Benchmark family 'rooms' (hmrl/envs/families.py; parameters and the reasons for them in
# docs/benchmark.md): the standard robot and sensor, scenarios from the family's generator,
# every goal checked reachable by a grid planner.
defaults:
  - standard
  - _self_

scenario:
  family: rooms
  difficulty: 0.5      # 0..1: where in each documented range the layouts are drawn
  rooms:               # hmrl.envs.family_config.RoomsConfig
    size: 10.0
    rooms: [2, 4]
    door_width: [1.2, 0.9]
    door_offset: 1.0
    furniture: [0, 2]
