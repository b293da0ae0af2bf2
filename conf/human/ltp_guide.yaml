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
  ltp_when: alert          # looks only while the console's stagnation alert is up (as the paper's operator is called);
                           # stalled: whenever LTPs may drive. alert on three tuning evaluations: +1.4 to +2.3 points over
                           # stalled, level with LTP-DRL (docs/results.md "The HM-DRL chooser, with paired noise")
  ltp_margin: 1.0          # m: overrides the system's target only when a shown one is >= 1 m nearer
                           # (chosen on the tuning range, docs/results.md "The HM-DRL chooser")
  ltp_sight: true          # ranks only the LTPs whose line passed the sight test (when any did): without it 32 of the 35
                           # maze episodes it lost against LTP-DRL began with a press for a point behind a wall;
                           # tuning range, five 30k policies: +0.6 over the person without it, level with LTP-DRL
                           # (docs/results.md "The person's line test")
