# H-MCDM with w_m rising from 0.5 to 0.9 over the first 200k frames (less human over time).
defaults:
  - hmcdm
  - _self_
schedule: linear
w_m: 0.5
w_end: 0.9
decay_frames: 200000
