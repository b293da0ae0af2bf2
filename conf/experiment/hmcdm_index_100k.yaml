# @package _global_
# hmcdm_100k with the takeover budget given robot 0 first (budget_order: index, the default
# until 2026-12-17): kept to reproduce the rows that showed what that allocation costs.
defaults:
  - hmcdm_100k
name: hmcdm_index_100k
human:
  simulated:
    budget_order: index
