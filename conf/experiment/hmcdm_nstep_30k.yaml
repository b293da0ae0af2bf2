# @package _global_
# hmcdm_imitation_30k with 5-step TD targets (algo.n_steps 5, hmrl.training.nstep): the
# collision and goal rewards (+-100) reach the states 5 steps before them in one update
# instead of five, and the operator's driving propagates along the executed (fused) actions
# (DQfD's reason for n-step returns with demonstrations). n chosen between 3 and 5 on tuning
# seeds 100-101, evaluation scenarios 100000-100099 (docs/results.md, "n-step targets").
defaults:
  - hmcdm_imitation_30k
name: hmcdm_nstep_30k
algo:
  n_steps: 5
