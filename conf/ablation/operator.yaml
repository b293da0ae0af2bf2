# @package _global_
# Which simulated operator trains H-MCDM (conf/human/): expert, novice, distracted.
#   hmrl-train -m +ablation=operator seed=0,1,2
hydra:
  sweeper:
    params:
      experiment: hmcdm_300k
      human: expert,novice,distracted
