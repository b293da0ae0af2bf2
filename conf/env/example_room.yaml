# The standard robot in the fixed example room of conf/maps/example_room.yaml.
defaults:
  - standard
  - _self_

scenario:
  map_file: conf/maps/example_room.yaml   # relative to the working directory
