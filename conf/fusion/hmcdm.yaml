# H-MCDM: a = w_m a_m + (1 - w_m) a_h while the human is active (paper: w_m = 0.5).
defaults:
  - none
  - _self_
mode: fuse
