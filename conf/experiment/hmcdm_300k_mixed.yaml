# @package _global_
# hmcdm_300k trained on the benchmark suite's mix of families (env=mixed, docs/benchmark.md)
# instead of the standard arena: a generalist policy. docs/results.md, "The benchmark suite".
defaults:
  - hmcdm_300k
  - override /env: mixed
name: hmcdm_300k_mixed
