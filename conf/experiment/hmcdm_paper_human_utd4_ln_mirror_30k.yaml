# @package _global_
# hmcdm_utd4_ln_mirror_30k (hmrl's best 30k-frame recipe: 5-step targets, four updates per
# frame, the normalised critic, mirrored transitions) with the `paper_human` operator instead
# of the expert (issue 14: does an operator at the paper's level, 62 % alone, still lift the
# learned policy above Basic-DRL? The reference is basic_drl_utd4_ln_mirror_30k.) Only the
# operator changes; the recipe's own operator settings are kept: the 20 % takeover budget and
# the 0.7 m danger distance. Nothing was tuned for it: docs/results.md, "The paper_human
# operator on the mirror recipe".
defaults:
  - hmcdm_utd4_ln_mirror_30k
  - override /human: paper_human
name: hmcdm_paper_human_utd4_ln_mirror_30k
human:
  simulated:
    takeover_budget: 0.2
    danger_distance: 0.7
