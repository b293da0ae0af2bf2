# The paper's networks (Fig. 3): actor 24-800-600-2, TFC/CFC critic 24-800-600-1.
actor_widths: [800, 600]
critic_widths: [800, 600]
critic_mode: trainable     # or reference_frozen: W_Ts, W_Ta, b_Ta never learn
critic_layer_norm: false   # true: the hidden layers normalised before their ReLU (RLPD; not in the paper)
