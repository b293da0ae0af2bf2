# @package _global_
# H-MCDM of docs/results.md: hmcdm_1h at the equal budget of 300k env frames, one torch thread
# (two runs share the 2 cores). hmrl-train -m experiment=basic_drl_300k,hmcdm_300k,model_100ep,model_500ep seed=0,1,2
defaults:
  - hmcdm_1h
  - override /train: budget_300k
name: hmcdm_300k
train:
  torch_threads: 1
