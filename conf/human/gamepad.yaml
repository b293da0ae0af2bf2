# A person on a gamepad steering robot 0 (use train.num_robots=1 for one robot).
operator: gamepad
gamepad_index: 0
gamepad_mapping: null      # a YAML with v_axis, w_axis, v_up_negative, w_left_positive, dead_zone
record_file: null          # e.g. sessions/today.jsonl: replayable with human=replay
robot: 0
