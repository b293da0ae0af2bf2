# @package _global_
# H-MCDM trained for only 100 episodes.
defaults:
  - override /fusion: hmcdm
  - override /human: expert
name: model_100ep
train:
  max_episodes: 100
