# @package _global_
# hmcdm_nstep_30k with two updates per env frame (algo.utd_ratio 2). Why: at 30k frames the
# buffer is small and the operator's share of it smaller, so each transition can carry more
# gradient steps before the budget ends; with one-step targets a second update made the 30k
# recipe worse, with 5-step targets it did not. Chosen on tuning seeds 100-101, evaluation
# scenarios 100000-100099, by the mean of the 10k and 30k success (76.0 % against 70.5 for
# hmcdm_nstep_30k; with model.critic_layer_norm=true as well 75.8, without the second
# update 69.5): docs/results.md, "More updates per frame, and a normalised critic".
defaults:
  - hmcdm_nstep_30k
name: hmcdm_utd2_30k
algo:
  utd_ratio: 2.0
