# novice's limits on expert_v3's driving: slower, noisier, answers fewer alerts.
defaults:
  - expert_v3
  - _self_
simulated:
  reaction_steps: 5
  command_noise: 0.15
  cruise_speed: 0.6
  alert_response: 0.5
