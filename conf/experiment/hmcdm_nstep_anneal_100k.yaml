# @package _global_
# hmcdm_imitation_anneal_100k (the 30k recipe carried on to 100k frames, imitation weight
# handed over from 2.5 to 0.4 between 30k and 60k) with hmcdm_nstep_30k's 5-step TD targets.
defaults:
  - hmcdm_imitation_anneal_100k
name: hmcdm_nstep_anneal_100k
algo:
  n_steps: 5
