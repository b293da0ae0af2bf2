# @package _global_
# The HM-DRL counterpart of ltp_drl_train: Algorithm 2 with the simulated person choosing LTPs
# (human=ltp_guide) during the continued training. Evaluate with experiment=hmdrl.
defaults:
  - ltp_drl_train
  - override /fusion: hmcdm
  - override /human: ltp_guide
name: hmdrl_train
