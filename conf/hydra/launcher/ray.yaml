# Ray sweeps: pip install -e ".[ray]"; hmrl-train -m hydra/launcher=ray ...
# (Hydra's Ray launcher on an existing cluster: ray.init(address="auto")).
defaults:
  - ray
ray:
  init:
    address: auto
  remote:
    num_cpus: 4
