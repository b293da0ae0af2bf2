# @package _global_
# The PVP-style baseline at small budgets, beside basic_drl_30k and hmcdm_30k: the same recipe,
# operator and 20 % takeover budget; takeover instead of fusion, proxy values instead of the
# env reward.
defaults:
  - basic_drl_30k
  - override /algo: pvp
  - override /fusion: takeover
  - override /human: expert
name: pvp_30k
human:
  simulated:
    takeover_budget: 0.2
