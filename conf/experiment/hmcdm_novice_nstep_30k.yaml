# @package _global_
# hmcdm_nstep_30k (the 30k-frame recipe with 5-step targets) with the `novice` operator instead
# of the expert (issue 14: H-MCDM trained with each preset; docs/results.md, "Each operator
# preset at 30k frames"). The recipe's own operator settings are kept: the 20 % takeover
# budget and the 0.7 m danger distance.
defaults:
  - hmcdm_nstep_30k
  - override /human: novice
name: hmcdm_novice_nstep_30k
human:
  simulated:
    takeover_budget: 0.2
    danger_distance: 0.7
