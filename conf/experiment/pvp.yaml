# @package _global_
# The PVP-style baseline (hmrl.training.pvp): takeover by the expert operator (a = a_h while
# active), proxy values on the takeovers, no env reward in the TD targets.
defaults:
  - override /algo: pvp
  - override /fusion: takeover
  - override /human: expert
name: pvp
