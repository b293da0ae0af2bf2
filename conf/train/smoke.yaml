# A few hundred frames: tests and a quick check that everything runs.
num_robots: 4
total_frames: 400
frames_per_batch: 40
max_wall_minutes: 0
log_every_frames: 100
eval_every_frames: 0
eval_episodes: 0
eval_every_minutes: 0
eval_at_frames: []
eval_seed: null
eval_first_scenario: 0
stop_at_eval_success: 0
init_from: null
actor_freeze_frames: 0
checkpoint_every_frames: 200
save_buffer: false
torch_threads: 1
max_episodes: 0            # > 0: stop after this many episodes (Model-100ep, Model-500ep)
min_start_goal_distance: null   # m; if set, replaces the env's for training episodes only
