# expert_v2 with a safety layer that reads the wall, not the noisiest beam (issue 14; chosen on
# the tuning scenarios 100000-100079 of every suite family, docs/results.md "expert_v3"):
# the scan through a 5-beam running median (the raw minimum over the front cone's 90 beams
# falls up to 0.2 m short with the lidar's range noise, so the raw layer stopped the robot at
# door jambs it had room to pass), and once stopped a full turn away from the nearest return
# instead of the plan's turn plus the turn away (the two cancelled when the plan turned towards
# the return, and the stopped robot crept into it on the env's action noise).
defaults:
  - expert_v2
  - _self_
simulated:
  safety_median: 5
  stop_turn: away
