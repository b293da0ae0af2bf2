# HM-DRL decision phase: the simulated person only picks LTPs (keys 0-9), never steers; it
# ranks them on the map its lidar revealed (map: sensor, from expert; map: "true" is the oracle).
defaults:
  - expert
  - _self_
simulated:
  bout_probability: 0.0
  alert_response: 0.0
  ltp_guidance: true
  ltp_decision_every: 10   # steps between looks at the numbered list (1 s)
  ltp_error_rate: 0.1      # presses a random shown number instead
  ltp_when: stalled        # looks only while LTPs may drive (the robot has stalled); alert: only while the stagnation alert is up
  ltp_margin: 1.0          # m: overrides the system's target only when a shown one is >= 1 m nearer
                           # (both chosen on the tuning range, docs/results.md "The HM-DRL chooser")
  ltp_sight: false         # true: ranks only the LTPs whose line passed the sight test (tuning range: +1.3 [-0.7, +3.3], not adopted)
