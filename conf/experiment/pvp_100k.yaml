# @package _global_
# The PVP-style baseline at small budgets, beside basic_drl_100k and hmcdm_100k: the same recipe,
# operator and 20 % takeover budget; takeover instead of fusion, proxy values instead of the
# env reward.
defaults:
  - basic_drl_100k
  - override /algo: pvp
  - override /fusion: takeover
  - override /human: expert
name: pvp_100k
human:
  simulated:
    takeover_budget: 0.2
