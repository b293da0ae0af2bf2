# Training on the suite: each episode from one family, drawn with these weights (a generalist
# policy). procedural = the standard arena of this config.
defaults:
  - standard
  - _self_

scenario:
  family: mixed
  mix:
    procedural: 1.0
    cul_de_sac: 1.0
    rooms: 1.0
    office: 1.0
    clutter: 1.0
    maze: 1.0
