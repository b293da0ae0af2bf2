# @package _global_
# H-MCDM trained for only 500 episodes (paper's Model-500ep); see model_100ep.
defaults:
  - hmcdm_300k
name: model_500ep
train:
  max_episodes: 500
algo:
  init_random_frames: 1024
