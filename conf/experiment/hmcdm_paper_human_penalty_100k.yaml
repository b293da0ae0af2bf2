# @package _global_
# hmcdm_paper_human_100k with the pre-tanh penalty of hmcdm_penalty_100k (1e-3): with the
# actor kept out of saturation, does an operator at the level of the paper's people lift the
# policy above basic_drl_penalty_100k (issues 14 and 17)?
defaults:
  - hmcdm_paper_human_100k
name: hmcdm_paper_human_penalty_100k
algo:
  preactivation_penalty: 1.0e-3
