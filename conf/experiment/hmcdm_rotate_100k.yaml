# @package _global_
# hmcdm_100k with the 20 % takeover budget spread over the robots (budget_order: rotate, now the
# default, so this equals hmcdm_100k; kept for the rows made under this name)
# instead of robot 0 first: is the budget's allocation what broke hmcdm_100k?
defaults:
  - hmcdm_100k
name: hmcdm_rotate_100k
human:
  simulated:
    budget_order: rotate
