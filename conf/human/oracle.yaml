# Privileged: plans on the true map (an upper bound on what an operator could contribute).
defaults:
  - expert
  - _self_
simulated:
  map: "true"
