# @package _global_
# H-MCDM at small budgets (issue 17): basic_drl_100k with the expert operator fused at w_m = 0.5,
# held to at most 20 % of the robot-steps in control (the literature's 27-29 % takeover is
# the level to beat).
defaults:
  - basic_drl_100k
  - override /fusion: hmcdm
  - override /human: expert
name: hmcdm_100k
human:
  simulated:
    takeover_budget: 0.2
