# The PVP-style baseline (hmrl.training.pvp; Peng et al., NeurIPS 2023): the critic learns
# proxy values from the human's takeovers (Q(s, a_h) -> +1, Q(s, a_m) -> -1) and TD(0)
# without the env reward; half of each batch comes from the human buffer.
defaults:
  - td3
  - _self_
objective: pvp
reward_scale: 0.0
proxy_value: 1.0
human_batch_share: 0.5
