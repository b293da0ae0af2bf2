# @package _global_
# HM-DRL (paper Sec. 4.3): LTP-DRL plus a person choosing LTPs with the number keys.
# Evaluate with: hmrl-eval experiment=hmdrl eval.checkpoint=<H-MCDM actor.pt>
defaults:
  - override /ltp: tuned
  - override /fusion: hmcdm
  - override /human: ltp_guide
name: hmdrl
eval:
  with_human: true
