# @package _global_
# hmcdm_utd2_30k with four updates per env frame and the normalised critic
# (model.critic_layer_norm): RLPD's pairing, LayerNorm in the critic being what keeps Q from
# extrapolating far off the data at high update ratios. Chosen over hmcdm_utd2_30k on tuning
# seeds 100-101, evaluation scenarios 100000-100099, by the mean of the 10k and 30k success
# (77.2 % against 76.0; within the noise of two seeds): docs/results.md, "More updates per
# frame, and a normalised critic". No Basic-DRL reference with this recipe was run.
defaults:
  - hmcdm_utd2_30k
name: hmcdm_utd4_ln_30k
algo:
  utd_ratio: 4.0
model:
  critic_layer_norm: true
