"""A digest of everything an env stack produces, to prove a refactor result-neutral.

Builds the stack of a run config (``hmrl.experiment.make_stack``, the phase's transforms,
operator and LTPs included), drives it collector-style (``step_and_maybe_reset``) with the
config's behaviour policy for a fixed number of steps, and hashes every tensor of every
step's output (``action``, ``next`` and the policy's own keys) in a fixed key order, plus the
stack's state dict at the end. Two code versions that print the same digest produced the
same episodes bit for bit.

Run: ``python scripts/stack_digest.py [--steps 600] [--robots 4] [--phase train|eval]
[--checkpoint PATH] [override ...]``, e.g. ``python scripts/stack_digest.py experiment=hmcdm``
or ``python scripts/stack_digest.py experiment=ltp_drl ltp=tuned --phase eval``. The machine
policy is ``--checkpoint`` (default: the committed Basic-DRL actor), run deterministically.
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ACTOR = ROOT / "docs/results/basic_drl_seed0/actor.pt"


def tensor_bytes(value: torch.Tensor) -> bytes:
    """The raw bytes of ``value`` with its dtype and shape, so equal digests mean equal
    tensors (not just equal bytes)."""
    value = value.detach().contiguous().cpu()
    head = f"{value.dtype}{tuple(value.shape)}".encode()
    return head + value.view(-1).view(torch.uint8).numpy().tobytes()


def update_digest(digest, tensordict) -> None:
    """Feeds every leaf of ``tensordict`` (sorted by key) into ``digest``."""
    for key in sorted(tensordict.keys(include_nested=True, leaves_only=True), key=str):
        digest.update(str(key).encode())
        digest.update(tensor_bytes(tensordict.get(key)))


def state_digest(digest, state) -> None:
    """Feeds a (nested) state dict: tensors by bytes, the rest by ``repr``."""
    if isinstance(state, dict):
        for key in sorted(state, key=str):
            digest.update(str(key).encode())
            state_digest(digest, state[key])
    elif isinstance(state, torch.Tensor):
        digest.update(tensor_bytes(state))
    elif isinstance(state, (list, tuple)):
        for item in state:
            state_digest(digest, item)
    else:
        digest.update(repr(state).encode())


def stack_digest(overrides: list[str], steps: int, robots: int, phase: str,
                 checkpoint: str | Path | None) -> tuple[str, int, int]:
    """(hex digest, episodes finished, robot-steps flagged stuck) of ``steps``
    collector-style steps (the stuck count shows whether the local-optimum rule fired)."""
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from hmrl.experiment import compose, make_stack
    from hmrl.training.policy import load_actor

    cfg = compose(overrides)
    stack = make_stack(cfg, phase, num_robots=robots)
    machine = None if cfg.fusion.mode == "human_only" else load_actor(checkpoint
                                                                        or DEFAULT_ACTOR)
    policy = stack.policy(machine)
    digest = hashlib.sha256()
    episodes = stuck = 0
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        td = stack.env.reset()
        update_digest(digest, td)
        for _ in range(steps):
            td = policy(td)
            out, td = stack.env.step_and_maybe_reset(td)
            update_digest(digest, out)
            episodes += int(out["next", "done"].sum())
            if ("info", "stuck") in out["next"].keys(include_nested=True):
                stuck += int(out["next", "info", "stuck"].sum())
    state_digest(digest, stack.state_dict())
    stack.close()
    return digest.hexdigest(), episodes, stuck


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--robots", type=int, default=4)
    parser.add_argument("--phase", choices=("train", "eval"), default="eval")
    parser.add_argument("--checkpoint", default=None,
                        help="actor.pt of the machine policy (default: committed Basic-DRL)")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of the run config")
    args = parser.parse_args()
    torch.set_num_threads(1)
    hexdigest, episodes, stuck = stack_digest(args.overrides, args.steps, args.robots, args.phase,
                                       args.checkpoint)
    print(f"{hexdigest}  steps={args.steps} robots={args.robots} phase={args.phase} "
          f"episodes={episodes} stuck={stuck} {' '.join(args.overrides)}")


if __name__ == "__main__":
    main()
