# @package _global_
# pvp_100k with the takeover budget given robot 0 first (budget_order: index, the default
# until 2026-12-17): kept to reproduce the rows made with that allocation.
defaults:
  - pvp_100k
name: pvp_index_100k
human:
  simulated:
    budget_order: index
