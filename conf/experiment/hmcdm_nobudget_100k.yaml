# @package _global_
# hmcdm_100k without the takeover budget: the expert operator takes what its bouts and alert
# answers take (about 46-48 % of the robot-steps in these runs). The budget's own effect.
defaults:
  - hmcdm_100k
name: hmcdm_nobudget_100k
human:
  simulated:
    takeover_budget: 1.0
