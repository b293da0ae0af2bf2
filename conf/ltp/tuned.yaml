# The paper's LTP settings with the weights swapped towards the goal (w1 = 0.7, w2 = 1.3):
# chosen on evaluation scenarios 0-199 of env=trap_field with the H-MCDM policy, where Table 1's
# w1 = 1.3, w2 = 0.7 made the robot wander and collide (docs/results.md, "Choosing the LTP
# defaults"). The default of ltp_drl and hmdrl; ltp=paper is Table 1.
defaults:
  - paper
  - _self_
w1: 0.7
w2: 1.3
