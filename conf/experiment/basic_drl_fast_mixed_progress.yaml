# @package _global_
# basic_drl_fast_mixed with the progress term (not in the paper; hmrl.reward.progress_reward):
# + k (d_t - d_{t+1}) per step, d the path distance to the goal through the free space (true
# map, 0.2 m clearance: the robot's radius). Why: on the mix, goals lie 6-15 m away behind
# walls, random exploration hardly ever reaches one, and standing still avoids the -100
# collision (Basic-DRL learned nothing there in 300k frames, docs/results.md "The benchmark
# suite"); a path-distance potential (Habitat PointNav's reward) gives a signal on every step.
# k = 5 per m, not tuned: at v_max (1 m/s, 0.1 m a step) straight along the path it pays 0.5 a
# step, the size of the paper's speed term 0.5 v, and ~50 over a 10 m path, half the goal reward.
defaults:
  - basic_drl_fast_mixed
name: basic_drl_fast_mixed_progress
env:
  reward:
    progress_weight: 5.0
    progress_distance: path
