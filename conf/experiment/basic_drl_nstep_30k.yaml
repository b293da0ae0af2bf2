# @package _global_
# basic_drl_30k with the 5-step TD targets of hmcdm_nstep_30k: its reference, so that the
# comparison at 10k / 30k frames separates the operator from the targets.
defaults:
  - basic_drl_30k
name: basic_drl_nstep_30k
algo:
  n_steps: 5
