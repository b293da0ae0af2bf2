# @package _global_
# Basic-DRL of docs/results.md: basic_drl_1h at the equal budget of 300k env frames, one torch
# thread (two runs share the 2 cores). The H-MCDM comparison: experiment=hmcdm_300k.
defaults:
  - basic_drl_1h
  - override /train: budget_300k
name: basic_drl_300k
train:
  torch_threads: 1
