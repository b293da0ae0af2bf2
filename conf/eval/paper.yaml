# The paper's 100 epochs x 50 episodes.
defaults:
  - default
  - _self_
epochs: 100
