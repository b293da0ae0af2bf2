# @package _global_
# hmcdm_100k with the operator stepping in where the policy doubts (issue 14 item 4) instead of
# at random moments: no voluntary bouts; a bout starts where the twin critics' disagreement at
# (s, a_m) is in the top 5 % of the last 5,000 robot-steps (and on stagnation alerts, as
# before); the same 20 % takeover budget, so the two differ in where the human's steps go.
defaults:
  - hmcdm_100k
name: hmcdm_doubt_100k
human:
  simulated:
    bout_probability: 0.0
    doubt_quantile: 0.95
    doubt_signal: disagreement
