# @package _global_
# H-MCDM at the 10k / 30k budgets of issue 17: hmcdm_imitation_100k (expert operator, 20 %
# takeover, w_m 0.5, the pre-tanh penalty, the imitation term) with three changes, chosen on
# tuning seeds 100-101 and evaluation scenarios 100000-100099 (docs/results.md, "A 30k-frame
# recipe"), each for a reason:
# - exploration std 0.3 -> 0.1 over the first 10k frames (0.8 -> 0.1 over 33k before): the
#   operator explores where it helps; a std of 0.8 spends most of a 10k budget at random;
# - the operator also steps in when the nearest return is closer than 0.7 m
#   (human.simulated.danger_distance: where its own safety layer starts to slow; the
#   takeover trigger of HACO-style learning), so the 20 % budget goes where the policy crashes;
# - imitation weight 2.5 instead of TD3+BC's 0.4: with a critic that has seen 10k frames the
#   operator's command is the better teacher (at 0.4 the 10k policy reached 22-27 %).
defaults:
  - hmcdm_imitation_100k
name: hmcdm_imitation_30k
algo:
  sigma_init: 0.3
  sigma_anneal_frames: 10000
  imitation_weight: 2.5
human:
  simulated:
    danger_distance: 0.7
train:
  total_frames: 30000
  eval_at_frames: [10000, 30000]
