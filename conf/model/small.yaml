# Narrower networks for the 2-core, 1-hour budget (same architecture).
actor_widths: [400, 300]
critic_widths: [400, 300]
critic_mode: trainable
critic_layer_norm: false   # true: the hidden layers normalised before their ReLU (RLPD; not in the paper)
