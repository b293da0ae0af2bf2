# @package _global_
# Algorithm 2 (paper Sec. 3.2) as written: LTP-DRL goes on learning. It starts from the H-MCDM
# policy of the same seed (train.init_from: the committed hmcdm_300k actor; its critics start
# fresh, so the actor is frozen for the first 50k frames while they learn its values, then
# moves at a tenth of the usual learning rate) and
# trains TD3 with the LTP goal in the state: a_m = M(s_t) + N_t, executed, (s, a, r, s')
# stored, TD3 updates. The reward is the env's, unchanged (docs/ltp.md, "Learning with LTPs").
# The frozen variant is experiment=ltp_drl on the H-MCDM checkpoint. Evaluate with
#   hmrl-eval experiment=ltp_drl eval.checkpoint=outputs/ltp_drl_train/seed0/actor.pt
defaults:
  - hmcdm_300k                 # its networks (400/300) and TD3 settings
  - override /fusion: none
  - override /human: none
  - override /ltp: tuned
name: ltp_drl_train
train:
  init_from: docs/results/hmcdm_300k_seed${seed}/actor.pt
  actor_freeze_frames: 50000   # 20k with lr 1e-3: the policy collapsed (docs/results.md)
  total_frames: 100000
  eval_every_frames: 25000
  eval_episodes: 50
  eval_first_scenario: 100000  # monitor on the tuning range, not on the reported scenarios
  torch_threads: 2
ltp:                           # Algorithm 2 as written: LTPs drive whenever the goal does not
  engage: always               # (the setting these runs were measured with; ltp=tuned now
  pull_back: false             # engages them only after a stall)
  obstacle_clearance: 0.4
  goal_distance: euclidean     # (straight-line d_g, as measured; ltp=tuned: along the revealed map)
algo:
  init_random_frames: 0        # the policy acts from the start
  sigma_init: 0.1              # the H-MCDM run's final exploration std, kept
  sigma_end: 0.1
  lr_actor: 1.0e-4             # fine-tuning a trained policy
