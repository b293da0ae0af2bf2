# @package _global_
# hmcdm_utd4_ln_30k with left-right mirror augmentation (algo.mirror_probability 0.5; see
# hmcdm_utd2_mirror_30k for why it is sound). Chosen on tuning seeds 100-101, evaluation
# scenarios 100000-100099, by the mean of the 10k and 30k success (85.8 % against 77.2 for
# hmcdm_utd4_ln_30k and 79.5 for hmcdm_utd2_mirror_30k): docs/results.md, "Mirrored
# transitions".
defaults:
  - hmcdm_utd4_ln_30k
name: hmcdm_utd4_ln_mirror_30k
algo:
  mirror_probability: 0.5
