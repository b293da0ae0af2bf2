# @package _global_
# LTP-DRL (paper Sec. 4.3): the H-MCDM policy driving to local target points, no human
# (ltp=tuned: Table 1 with w1, w2 swapped; ltp=paper for Table 1 itself).
# Evaluate with: hmrl-eval experiment=ltp_drl eval.checkpoint=<H-MCDM actor.pt>
defaults:
  - override /ltp: tuned
name: ltp_drl
