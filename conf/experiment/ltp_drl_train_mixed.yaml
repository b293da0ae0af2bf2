# @package _global_
# Algorithm 2 on the suite's families: the whole H-MCDM learner (train.init_from: an hmcdm_300k
# run's checkpoints/last.pt: actor, critics, targets, optimisers) goes on learning for 100k
# frames on env=mixed (each episode from the procedural arena or one of the five families)
# with hmrl's LTP defaults (ltp=tuned) in the training stack, so the goal part of every stored
# state is the target in force. Its control is drl_train_mixed (the same without LTPs).
# Evaluate with experiment=ltp_drl eval.checkpoint=<run>/actor.pt (docs/results.md,
# "Algorithm 2 on the families").
defaults:
  - hmcdm_300k                 # its networks (400/300), TD3 settings and one torch thread
  - override /env: mixed
  - override /fusion: none
  - override /human: none
  - override /ltp: tuned
name: ltp_drl_train_mixed
train:
  # the whole learner of the H-MCDM run retrained with its checkpoint kept (docs/results.md:
  # hmrl-train experiment=hmcdm_300k seed=<s> hydra.run.dir=outputs/hmcdm_retrain/seed<s>)
  init_from: outputs/hmcdm_retrain/seed${seed}/checkpoints/last.pt
  total_frames: 100000
  eval_every_frames: 25000
  eval_episodes: 50
  eval_first_scenario: 100000  # monitor on the tuning range, not on the reported scenarios
algo:
  init_random_frames: 0        # the policy acts from the start
  sigma_init: 0.1              # the H-MCDM run's final exploration std, kept
  sigma_end: 0.1
