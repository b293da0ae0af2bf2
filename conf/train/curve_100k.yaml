# A learning curve at small budgets (issue 17): 100k env frames, 100 evaluation episodes on
# fixed scenarios once the run passes 10k, 30k, 60k and 100k frames (evals.csv; report.py
# --curves, plot.py curves). Longer: train.total_frames=300000
# 'train.eval_at_frames=[10000,30000,100000,300000]'.
defaults:
  - default
  - _self_
total_frames: 100000
max_wall_minutes: 0
eval_every_frames: 0
eval_every_minutes: 0
eval_at_frames: [10000, 30000, 60000, 100000]
eval_episodes: 100
log_every_frames: 2500
checkpoint_every_frames: 10000
