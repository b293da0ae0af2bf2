# Privileged: plans on the true map (an upper bound on what an operator could contribute).
defaults:
  - expert
  - _self_
simulated:
  map: "true"
  resolution: 0.1          # planned once per episode
