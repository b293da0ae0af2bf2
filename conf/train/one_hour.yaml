# The Basic-DRL budget of issue 3: at most 60 minutes of wall time on a 2-core machine.
defaults:
  - default
  - _self_
total_frames: 1500000
max_wall_minutes: 60
eval_every_frames: 100000
eval_episodes: 48
checkpoint_every_frames: 25000
