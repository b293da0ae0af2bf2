# @package _global_
# hmcdm_paper_human_penalty_100k with the imitation term of hmcdm_imitation_100k: does cloning
# a paper-level operator (62 % alone, noisy and late) help or copy its mistakes?
defaults:
  - hmcdm_paper_human_penalty_100k
name: hmcdm_paper_human_imitation_100k
algo:
  imitation_weight: 0.4
