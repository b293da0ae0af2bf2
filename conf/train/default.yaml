num_robots: 16
total_frames: 300000
frames_per_batch: 256
max_wall_minutes: 0        # 0 = no limit; else checkpoint and stop after this much training
                           # time (periodic evaluations excluded)
log_every_frames: 5000
eval_every_frames: 50000
eval_episodes: 48         # per periodic evaluation (0: none); each adds a row to evals.csv
eval_every_minutes: 0      # also evaluate every this many minutes of training time (0: off)
eval_at_frames: []         # and at these frame counts, e.g. [10000,30000,100000,300000]
eval_seed: null            # the evaluations' noise seed; null: the run's seed
eval_first_scenario: 0     # their scenarios: evaluation scenarios from this index on
stop_at_eval_success: 0    # > 0: stop at the first periodic evaluation reaching this success
init_from: null            # a last.pt or actor.pt to start from (Algorithm 2: ltp_drl_train)
actor_freeze_frames: 0     # no actor updates for this many frames (fresh critics learn first)
checkpoint_every_frames: 25000
save_buffer: false         # true: the replay buffer is dumped with each checkpoint
torch_threads: 1
max_episodes: 0            # > 0: stop after this many episodes (Model-100ep, Model-500ep)
min_start_goal_distance: null   # m; if set, replaces the env's for training episodes only
