# A fixed map as a list of primitives (world frame, metres, radians); see docs/maps.md.
name: example_room
size: [8, 6]           # bounds [-4, 4] x [-3, 3]; walls are added unless walls: false
obstacles:
  - {type: box, center: [-1.0, 0.5], size: [0.2, 4.0]}
  - {type: box, center: [1.5, -1.0], size: [2.0, 0.2], yaw: 0.3}
  - {type: cylinder, center: [2.5, 1.5], radius: 0.35}
start: [-3.0, -2.0, 0.0]   # x, y, yaw; omit to sample
# goal omitted: sampled per episode with the scenario clearances
