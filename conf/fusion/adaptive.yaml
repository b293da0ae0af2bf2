# H-MCDM with w_m from the surroundings: 0.3 within 0.5 m of an obstacle, 0.9 beyond 2 m.
defaults:
  - hmcdm
  - _self_
schedule: adaptive
w_m: 0.3
w_end: 0.9
near: 0.5
far: 2.0
