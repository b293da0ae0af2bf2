# A recorded session (hmrl-teleop --record FILE) played back: human=replay human.replay_file=FILE
operator: replay
replay_file: null      # required: the JSONL file of the recorded session
record_file: null
robot: 0
