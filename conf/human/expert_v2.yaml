# The expert, driving better in narrow spaces (issue 14; tuned on scenarios 100000-100079 of
# every suite family, docs/hmcdm.md "expert_v2"): an occupancy grid instead of permanent hits
# (noisy short returns in front of walls carved away, so 0.9 m doors stay open on the map),
# 0.1 m cells, an inflation of 0.35 m (the collision range: plans no longer lead into it),
# a squeeze to 0.25 m when the map shows no way at 0.35 m, and sight pursuit (no shortcut
# through a door jamb; the speed capped for tight turns). Human factors as `expert`.
defaults:
  - expert
  - _self_
simulated:
  resolution: 0.1
  replan_every: 10
  inflation: 0.35
  squeeze_inflation: 0.25
  map_update: occupancy
  carve_margin: 0.1
  pursuit: sight
