num_robots: 16
total_frames: 300000
frames_per_batch: 256
max_wall_minutes: 0        # 0 = no wall-clock limit; else checkpoint and stop after it
log_every_frames: 5000
eval_every_frames: 50000
eval_episodes: 48
checkpoint_every_frames: 25000
save_buffer: false         # true: the replay buffer is dumped with each checkpoint
torch_threads: 1
max_episodes: 0            # > 0: stop after this many episodes (Model-100ep, Model-500ep)
min_start_goal_distance: null   # m; if set, replaces the env's for training episodes only
