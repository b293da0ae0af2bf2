# Rarely looks: few bouts, misses most alerts.
defaults:
  - expert
  - _self_
simulated:
  bout_probability: 0.005
  alert_response: 0.2
