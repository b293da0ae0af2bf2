"""Training with a person in the loop: the learner runs beside the control loop.

In :func:`~hmrl.training.train` the collector alternates a batch of env steps and a batch of
updates, which is fine for a simulated operator but would freeze a person's window (and robot)
during every update batch. :class:`LiveTrainer` keeps the same pieces — the training env with
the H-MCDM transforms (``_make_train_env``), ``make_td3``, ``make_exploration_policy``,
``make_replay_buffer``, ``store_executed_action``, ``td3_update`` — but steps the env one
control step at a time in the caller's thread and runs the updates in a
:class:`BackgroundLearner` thread. The control loop drives with its own copy of the actor,
refreshed from the learner every ``sync_every`` steps, so it never waits for an update.
"""

from __future__ import annotations

import copy
import json
import threading
import time
from pathlib import Path

import torch
from tensordict import TensorDictBase

from hmrl.config import to_dict
from hmrl.human import HMCDM_KEYS, store_executed_action
from hmrl.training.config import RunConfig
from hmrl.training.td3 import (
    REPLAY_KEYS,
    TD3,
    make_exploration_policy,
    make_replay_buffer,
    make_td3,
    td3_update,
)

__all__ = ["BackgroundLearner", "LiveTrainer"]


class BackgroundLearner:
    """Runs ``td3_update`` on ``buffer`` in a daemon thread, ``utd_ratio`` updates per offered
    frame once ``init_random_frames`` have been collected; publishes a copy of the actor's
    parameters every ``publish_every`` updates (:meth:`actor_state`)."""

    def __init__(self, td3: TD3, buffer, algo, publish_every: int = 20) -> None:
        self.td3, self.buffer, self.algo = td3, buffer, algo
        self.publish_every = publish_every
        self.updates = 0
        self.error: BaseException | None = None
        self._budget = 0.0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._snapshot = _clone(td3.actor.state_dict())
        self._thread = threading.Thread(target=self._run, name="hmrl-learner", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()
        if self.error is not None:
            raise RuntimeError("the background learner failed") from self.error

    def offer(self, frames: int, total_frames: int) -> None:
        """``frames`` new frames are in the buffer (``total_frames`` so far)."""
        if total_frames >= self.algo.init_random_frames and \
                len(self.buffer) >= self.algo.batch_size:
            with self._lock:
                self._budget += frames * self.algo.utd_ratio

    def actor_state(self) -> dict:
        with self._lock:
            return self._snapshot

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                with self._lock:
                    ready = self._budget >= 1
                    if ready:
                        self._budget -= 1
                if not ready:
                    time.sleep(0.002)
                    continue
                td3_update(self.td3, self.buffer.sample(), self.algo.policy_delay)
                self.updates += 1
                if self.updates % self.publish_every == 0:
                    snapshot = _clone(self.td3.actor.state_dict())
                    with self._lock:
                        self._snapshot = snapshot
        except BaseException as err:  # reported by stop()
            self.error = err


def _clone(state: dict) -> dict:
    return {k: v.detach().clone() for k, v in state.items()}


class LiveTrainer:
    """H-MCDM training one control step at a time (see the module docstring).

    ``step(td)`` acts (random for the first ``algo.init_random_frames`` frames, then the
    control actor plus exploration noise), executes through the H-MCDM transforms, stores the
    executed (fused) action in the replay buffer and returns ``(out, next_td)`` like
    ``env.step_and_maybe_reset``. ``close()`` stops the learner and writes ``actor.pt``,
    ``config.json`` and ``summary.json`` into ``run_dir``.
    """

    def __init__(self, cfg: RunConfig, run_dir: str | Path, sync_every: int = 25) -> None:
        from hmrl.training.loop import _make_train_env

        if cfg.fusion.mode == "none":
            raise ValueError("LiveTrainer trains with a person: set fusion (e.g. fusion=hmcdm)")
        self.cfg, self.run_dir, self.sync_every = cfg, Path(run_dir), sync_every
        self.run_dir.mkdir(parents=True, exist_ok=True)
        torch.manual_seed(cfg.seed)
        self.env, self.weight = _make_train_env(cfg)
        spec = self.env.action_spec_unbatched
        self.td3 = make_td3(spec, cfg.model, cfg.algo,
                            state_dim=self.env.observation_spec["observation"].shape[-1])
        self.control = copy.deepcopy(self.td3.actor)
        self.policy, self.noise = make_exploration_policy(self.control, spec, cfg.algo)
        self.buffer = make_replay_buffer(cfg.algo, scratch_dir=str(self.run_dir / "buffer"))
        self.learner = BackgroundLearner(self.td3, self.buffer, cfg.algo)
        self.frames = self.episodes = 0
        self._t0 = time.perf_counter()
        self.learner.start()

    def reset(self) -> TensorDictBase:
        return self.env.reset()

    def step(self, td: TensorDictBase):
        if self.frames < self.cfg.algo.init_random_frames:
            td["action"] = self.env.full_action_spec["action"].rand()
        else:
            with torch.no_grad():
                td = self.policy(td)
        out, nxt = self.env.step_and_maybe_reset(td)
        data = store_executed_action(out.clone())
        self.buffer.extend(data.reshape(-1).select(*REPLAY_KEYS, *HMCDM_KEYS))
        n = data.numel()
        self.frames += n
        self.episodes += int(out["next", "done"].sum())
        self.noise.step(n)
        self.weight.step(n)
        self.learner.offer(n, self.frames)
        if self.frames % self.sync_every == 0:
            self.control.load_state_dict(self.learner.actor_state())
        return out, nxt

    def close(self) -> dict:
        self.learner.stop()
        cfg = self.cfg
        torch.save({"config": to_dict(cfg), "actor": self.td3.actor.state_dict(),
                    "frames": self.frames}, self.run_dir / "actor.pt")
        (self.run_dir / "config.json").write_text(json.dumps(to_dict(cfg), indent=2) + "\n")
        summary = {"name": cfg.name, "seed": cfg.seed, "frames": self.frames,
                   "updates": self.learner.updates, "episodes": self.episodes,
                   "wall_s": round(time.perf_counter() - self._t0, 1)}
        (self.run_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        self.env.close()
        return summary
