# @package _global_
# LTP-DRL (paper Sec. 4.3): the H-MCDM policy driving to local target points, no human.
# Evaluate with: hmrl-eval experiment=ltp_drl eval.checkpoint=<H-MCDM actor.pt>
defaults:
  - override /ltp: paper
name: ltp_drl
