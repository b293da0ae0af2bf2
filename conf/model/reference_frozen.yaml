# The critic of the widely used public implementation: the TFC/CFC weights are read through
# .data there, so they keep their initial values.
defaults:
  - paper
  - _self_
critic_mode: reference_frozen
