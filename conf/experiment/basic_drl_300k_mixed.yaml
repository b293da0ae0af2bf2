# @package _global_
# basic_drl_300k trained on the benchmark suite's mix of families (env=mixed, docs/benchmark.md)
# instead of the standard arena: a generalist policy. docs/results.md, "The benchmark suite".
defaults:
  - basic_drl_300k
  - override /env: mixed
name: basic_drl_300k_mixed
