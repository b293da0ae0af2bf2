# paper_human's human limits on expert_v2's driving (issue 14): 0.5 s reaction, twice the
# expert's command noise, attention lapses with the stick held still. The lapse rate is
# calibrated again to the paper's people (62.2 % alone on `standard`), on the tuning
# scenarios 100000-100199 (200 episodes, noise seed 0): lapses 0 / 0.01 / 0.02 / 0.025 /
# 0.03 / 0.04 per engaged step gave 87.0 / 76.0 / 66.5 / 63.0 / 52.5 / 47.0 %.
defaults:
  - expert_v2
  - _self_
simulated:
  reaction_steps: 5
  command_noise: 0.1
  lapse_probability: 0.025
  lapse_steps: [5, 20]
