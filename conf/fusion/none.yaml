# No fusion: the policy's action is executed (Basic-DRL).
mode: none
schedule: constant
w_m: 0.5
w_end: 0.9
decay_frames: 200000
near: 0.5
far: 2.0
alert_window: 30
