"""Evaluate a policy: ``python scripts/evaluate.py eval.checkpoint=PATH [env=...]``
(same as the ``hmrl-eval`` console script)."""

from hmrl.cli import eval_main

if __name__ == "__main__":
    eval_main()
