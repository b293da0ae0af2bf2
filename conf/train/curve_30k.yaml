# A learning curve at small budgets (issue 17): 30k env frames, 100 evaluation episodes on
# fixed scenarios once the run passes 5k, 10k, 20k and 30k frames (evals.csv; scripts/plot.py
# curves). Longer curves: train.total_frames=300000 'train.eval_at_frames=[10000,30000,100000,300000]'.
defaults:
  - default
  - _self_
total_frames: 30000
max_wall_minutes: 0
eval_every_frames: 0
eval_every_minutes: 0
eval_at_frames: [5000, 10000, 20000, 30000]
eval_episodes: 100
log_every_frames: 2500
checkpoint_every_frames: 10000
