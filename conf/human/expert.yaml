# A simulated operator who sees only the lidar's view (like the paper's operators), reacts in
# 0.2 s, intervenes in bouts and answers most stagnation alerts.
operator: simulated
simulated:
  map: sensor
  resolution: 0.2          # planning grid (m); the sensor map replans on it
  inflation: 0.5
  lookahead: 0.8
  cruise_speed: 0.8
  reaction_steps: 2
  command_noise: 0.05
  bout_probability: 0.02
  bout_steps: [20, 80]
  alert_response: 0.8
  compensation: none
  replan_every: 20
