# The paper's Human strategy: the executed action is a_h.
defaults:
  - none
  - _self_
mode: human_only
