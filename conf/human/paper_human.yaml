# Calibrated to the paper's people: 62.2 % success alone in the standard arena (Table 2).
# The expert's planning and safety layer with human limits, each at a plausible value:
# - reaction_steps 5: 0.5 s from seeing to acting (human choice reaction times: 0.4-0.6 s);
# - command_noise 0.1: twice the expert's tremor on (v, omega);
# - attention lapses: 1 % per engaged step (one every ~10 s), 0.5-2 s with the stick held
#   still. lapse_probability is the calibrated one: with 5 / 0.1 alone the operator reached
#   76.5 %; lapses 0.01 / 0.02 / 0.04 gave 61.0 / 54.5 / 42.5 % (standard, tuning scenarios
#   100000-100199, noise seed 0; docs/hmcdm.md).
defaults:
  - expert
  - _self_
simulated:
  reaction_steps: 5
  command_noise: 0.1
  lapse_probability: 0.01
  lapse_steps: [5, 20]
