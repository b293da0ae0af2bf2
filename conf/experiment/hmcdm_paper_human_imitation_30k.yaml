# @package _global_
# hmcdm_imitation_30k with the paper_human operator (62 % alone on standard: 0.5 s reactions,
# noise 0.1, attention lapses; conf/human/paper_human.yaml): does the small-budget recipe
# need an expert?
defaults:
  - hmcdm_imitation_30k
  - override /human: paper_human
name: hmcdm_paper_human_imitation_30k
human:
  simulated:
    takeover_budget: 0.2
    danger_distance: 0.7
