# TD3 (hmrl.training.AlgoConfig). Table 1: lr 0.001, policy delay 2.
gamma: 0.99
tau: 0.005                 # the text's value; Table 1 says 0.05 (docs/design-choices.md)
lr_actor: 1.0e-3
lr_critic: 1.0e-3
fused_adam: true
policy_noise: 0.2          # target policy smoothing
noise_clip: 0.5
policy_delay: 2
loss_function: l2          # TorchRL's default would be smooth_l1; the paper's L is squared
batch_size: 128
utd_ratio: 0.25            # gradient updates per env frame
buffer_size: 1000000
buffer_storage: tensor     # or memmap
init_random_frames: 5000
sigma_init: 1.0            # exploration std (actor space), annealed linearly
sigma_end: 0.1
sigma_anneal_frames: 500000
forced_turn_near_obstacles: false
forced_turn_distance: 0.6
forced_turn_probability: 0.15
objective: td3             # td3 | pvp (the PVP-style baseline, conf/algo/pvp.yaml)
reward_scale: 1.0          # env reward in the TD targets
proxy_value: 1.0           # pvp only: Q(s, a_h) -> +1, Q(s, a_m) -> -1 on takeovers
human_batch_share: 0.5     # pvp only: share of each batch from the human buffer
preactivation_penalty: 0.0 # > 0: + that x mean(pre-tanh actor output ^ 2) in the actor loss
imitation_weight: 0.0      # > 0: + that x mean|Q| x mean((a - a_h)^2) on human rows (TD3+BC; 0.4 = alpha 2.5)
imitation_weight_end: null # a number: the weight goes linearly to it over imitation_anneal_frames (null: constant)
imitation_anneal_frames: 0
imitation_anneal_start: 0  # env frames the weight is held before the anneal begins
n_steps: 1                 # > 1: n-step TD targets over the executed actions (hmrl.training.nstep); 1: TD3
takeover_cost: 0.0         # > 0: subtracted from the reward of each step after which the operator takes over (HACO; hmrl.training.takeover)
mirror_probability: 0.0    # > 0: that share of sampled transitions replaced by their left-right mirror image (hmrl.training.mirror; 0.5: symmetric batches)
actor_average_frames: 0    # > 0: evaluate and save a moving average of the actor (time constant in env frames; the trained actor goes to evals_online.csv); 0: the last iterate, as in the paper
