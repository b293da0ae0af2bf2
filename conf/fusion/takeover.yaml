# Takeover (the human-in-the-loop literature: HG-DAgger, HACO, PVP): while the human is active
# the executed action is a_h (w_m = 0); otherwise a_m.
defaults:
  - hmcdm
  - _self_
w_m: 0.0
