# @package _global_
# H-MCDM trained for only 100 episodes (paper's Model-100ep): the hmcdm_300k recipe, stopped
# after 100 finished episodes, with 1,024 random frames instead of 10k (else 100 episodes end
# before the policy ever acts).
defaults:
  - hmcdm_300k
name: model_100ep
train:
  max_episodes: 100
algo:
  init_random_frames: 1024
