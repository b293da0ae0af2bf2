# @package _global_
# The paper's Basic-DRL: TD3 with the TFC/CFC critic, no human, no LTP.
name: basic_drl
