# @package _global_
# hmcdm_100k with the paper_human operator (62 % alone on standard: 0.5 s reactions, noise
# 0.1, attention lapses) instead of the expert (92 %): does an operator at the level of the
# paper's people still lift the policy above basic_drl_100k (issues 14 and 17)? The same 20 %
# takeover budget.
defaults:
  - hmcdm_100k
  - override /human: paper_human
name: hmcdm_paper_human_100k
