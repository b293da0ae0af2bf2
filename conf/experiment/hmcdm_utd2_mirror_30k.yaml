# @package _global_
# hmcdm_utd2_30k with left-right mirror augmentation (algo.mirror_probability 0.5): each
# sampled transition is replaced by its mirror image with probability 1/2
# (hmrl.training.mirror). Why: the robot, its lidar and the reward are symmetric about the
# robot's x axis, so a mirrored transition is a real one of the mirrored arena; at a 30k-frame
# budget that doubles what the learner sees at no cost in env frames. Chosen on tuning seeds
# 100-101, evaluation scenarios 100000-100099, by the mean of the 10k and 30k success (79.5 %
# against 76.0 for hmcdm_utd2_30k): docs/results.md, "Mirrored transitions".
defaults:
  - hmcdm_utd2_30k
name: hmcdm_utd2_mirror_30k
algo:
  mirror_probability: 0.5
