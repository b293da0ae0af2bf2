# The equal env-step budget of the H-MCDM comparison (issue 4): 300k frames, no wall limit.
defaults:
  - default
  - _self_
total_frames: 300000
max_wall_minutes: 0
eval_every_frames: 100000
eval_episodes: 48
checkpoint_every_frames: 25000
