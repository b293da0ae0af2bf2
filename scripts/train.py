"""Train a policy: ``python scripts/train.py experiment=basic_drl [key=value ...]``
(same as the ``hmrl-train`` console script)."""

from hmrl.cli import train_main

if __name__ == "__main__":
    train_main()
