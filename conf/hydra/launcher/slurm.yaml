# Slurm sweeps: hmrl-train -m hydra/launcher=slurm hydra.launcher.partition=<yours> ...
# (Hydra's submitit launcher; one Slurm job per sweep job; outputs under the sweep dir.)
defaults:
  - submitit_slurm
timeout_min: 240
cpus_per_task: 4
mem_gb: 16
nodes: 1
tasks_per_node: 1
gpus_per_node: 0
array_parallelism: 32
partition: null
