# @package _global_
# The control of ltp_drl_train_mixed: the same continuation of the whole H-MCDM learner on
# env=mixed for 100k frames, without LTPs (the goal in the state is the global goal) and
# without the human. What ltp_drl_train_mixed gains over this is what the LTPs in the state
# (Algorithm 2) add; what this gains over the H-MCDM policy is what training on the families adds.
defaults:
  - ltp_drl_train_mixed
  - override /ltp: none
name: drl_train_mixed
