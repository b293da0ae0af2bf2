# @package _global_
# H-MCDM trained for only 500 episodes.
defaults:
  - override /fusion: hmcdm
  - override /human: expert
name: model_500ep
train:
  max_episodes: 500
