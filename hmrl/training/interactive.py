"""Training with a person in the loop: the learner runs beside the control loop.

In :func:`~hmrl.training.train` the collector alternates a batch of env steps and a batch of
updates, which is fine for a simulated operator but would freeze a person's window (and robot)
during every update batch. :class:`LiveTrainer` builds the same parts — the training stack
(:func:`~hmrl.stack.make_stack`), the :class:`~hmrl.training.learner.Learner`, the behaviour
policy with random warm-up and fusion — but steps the env one control step at a time in the
caller's thread and runs the learner's updates in a :class:`BackgroundLearner` thread. The
control loop drives with its own copy of the actor, refreshed from the learner every
``sync_every`` steps, so it never waits for an update.
"""

from __future__ import annotations

import copy
import json
import threading
import time
from pathlib import Path

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential

from hmrl.config import to_dict
from hmrl.stack import make_stack
from hmrl.training.config import RunConfig
from hmrl.training.exploration import RandomWarmup
from hmrl.training.learner import Learner
from hmrl.training.loop import save_policy, write_summary

__all__ = ["BackgroundLearner", "LiveTrainer"]


class BackgroundLearner:
    """Runs the :class:`~hmrl.training.learner.Learner`'s owed updates in a daemon thread
    (``utd_ratio`` per offered frame once the warm-up is over); publishes a copy of the actor's
    parameters every ``publish_every`` updates (:meth:`actor_state`). The replay buffer is
    TorchRL's, which locks its own reads and writes."""

    def __init__(self, learner: Learner, publish_every: int = 20) -> None:
        self.learner = learner
        self.publish_every = publish_every
        self.updates = 0
        self.error: BaseException | None = None
        self._budget = 0.0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._snapshot = _clone(learner.actor.state_dict())
        self._thread = threading.Thread(target=self._run, name="hmrl-learner", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()
        if self.error is not None:
            raise RuntimeError("the background learner failed") from self.error

    def offer(self, data: TensorDictBase) -> None:
        """Store a step's transitions; the updates they allow are run in the thread."""
        with self._lock:
            self.learner.observe(data)

    def actor_state(self) -> dict:
        with self._lock:
            return self._snapshot

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                with self._lock:  # claimed under the lock: observe() adds to the same debt
                    ready = self.learner.owed() >= 1
                    if ready:
                        self.learner.claim()
                if not ready:
                    time.sleep(0.002)
                    continue
                self.learner.update(claimed=True)
                self.updates += 1
                if self.updates % self.publish_every == 0:
                    snapshot = _clone(self.learner.actor.state_dict())
                    with self._lock:
                        self._snapshot = snapshot
        except BaseException as err:  # reported by stop()
            self.error = err


def _clone(state: dict) -> dict:
    return {k: v.detach().clone() for k, v in state.items()}


class LiveTrainer:
    """H-MCDM training one control step at a time (see the module docstring).

    ``step(td)`` acts (random for the first ``algo.init_random_frames`` frames, then the
    control actor plus exploration noise, fused with the person's command), executes, stores
    the executed action in the replay buffer and returns ``(out, next_td)`` like
    ``env.step_and_maybe_reset``. ``close()`` stops the learner and writes ``actor.pt``,
    ``config.json`` and ``summary.json`` into ``run_dir``.
    """

    def __init__(self, cfg: RunConfig, run_dir: str | Path, sync_every: int = 25) -> None:
        if cfg.fusion.mode == "none":
            raise ValueError("LiveTrainer trains with a person: set fusion (e.g. fusion=hmcdm)")
        self.cfg, self.run_dir, self.sync_every = cfg, Path(run_dir), sync_every
        self.run_dir.mkdir(parents=True, exist_ok=True)
        torch.manual_seed(cfg.seed)
        self.stack = make_stack(cfg, "train")
        self.env = env = self.stack.env
        spec = env.action_spec_unbatched
        self.learner = Learner(spec, env.observation_spec["observation"].shape[-1], cfg.model,
                               cfg.algo, scratch_dir=str(self.run_dir / "buffer"),
                               weight=self.stack.weight)
        # the control loop's actor is a copy, refreshed from the learner's
        self.control = copy.deepcopy(self.learner.actor)
        machine = TensorDictSequential(self.control, *list(self.learner.exploration.module)[1:])
        self.policy = self.stack.policy(RandomWarmup(machine, spec,
                                                     cfg.algo.init_random_frames))
        self.background = BackgroundLearner(self.learner)
        self.frames = self.episodes = 0
        self._t0 = time.perf_counter()
        self.background.start()

    def reset(self) -> TensorDictBase:
        return self.env.reset()

    def step(self, td: TensorDictBase):
        with torch.no_grad():
            td = self.policy(td)
        out, nxt = self.env.step_and_maybe_reset(td)
        self.background.offer(out.clone())
        self.frames += out.numel()
        self.episodes += int(out["next", "done"].sum())
        if self.frames % self.sync_every == 0:
            self.control.load_state_dict(self.background.actor_state())
        return out, nxt

    def close(self) -> dict:
        self.background.stop()
        cfg = self.cfg
        save_policy(self.run_dir, cfg, self.learner.deployed_actor, self.frames)
        (self.run_dir / "config.json").write_text(json.dumps(to_dict(cfg), indent=2) + "\n")
        summary = write_summary(self.run_dir, cfg, self.frames, self.background.updates,
                                self.episodes, time.perf_counter() - self._t0)
        self.stack.close()
        return summary
