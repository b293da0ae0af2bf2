# paper_human's human limits on expert_v3's driving (issue 14): 0.5 s reaction, twice the
# expert's command noise, attention lapses with the stick held still. The lapse rate is
# calibrated again to the paper's people (62.2 % alone on `standard`), on the tuning
# scenarios 100000-100199 (200 episodes, noise seed 0): lapses 0 / 0.02 / 0.025 / 0.03 /
# 0.035 / 0.04 per engaged step gave 80.0 / 65.0 / 62.0 / 54.0 / 50.0 / 49.5 %
# (docs/results.md, "expert_v3").
defaults:
  - expert_v3
  - _self_
simulated:
  reaction_steps: 5
  command_noise: 0.1
  lapse_probability: 0.025
  lapse_steps: [5, 20]
