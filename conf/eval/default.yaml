# The evaluation protocol: epochs x episodes_per_epoch on the fixed evaluation scenarios.
epochs: 20
episodes_per_epoch: 50
num_robots: 25
checkpoint: null
out_dir: null
with_human: false
scripted: null      # or gap_follower: the scripted reference controller
first_scenario: 0   # scenarios first_scenario + 0, 1, ...: reports use 0; tune on e.g. 100000
torch_threads: 1    # torch threads while evaluating: fixed, so outcomes do not depend on the cores
trace: false        # also write traces.npz: poses and LTP targets per step of every episode
