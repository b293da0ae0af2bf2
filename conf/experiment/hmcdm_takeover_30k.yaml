# @package _global_
# hmcdm_nstep_30k with HACO's intervention cost (algo.takeover_cost, hmrl.training.takeover):
# the step after which the operator takes over has 10 subtracted from its env reward. Why: the
# 30k policies fail by collisions where the operator did not drive (docs/results.md, "A
# 30k-frame recipe"); with the operator stepping in at 0.7 m the policy's own near-crashes end
# in a rescue, so the critic seldom sees what led there. 10 is a tenth of the collision
# penalty (a takeover averts a collision that would not always have happened) and about 20
# steps of the best driving reward; set by that reasoning, not tuned (one value, tuning seeds
# 100-101 first; docs/results.md, "A cost on takeovers").
defaults:
  - hmcdm_nstep_30k
name: hmcdm_takeover_30k
algo:
  takeover_cost: 10.0
