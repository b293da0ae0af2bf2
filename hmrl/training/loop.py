"""The training loop: a TorchRL ``Collector`` over the batched env, TD3 updates, logging,
periodic evaluation and checkpoints. One loop for every experiment; they differ in config."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
import torch
from torchrl.collectors import Collector
from torchrl.envs import RewardSum

from hmrl.config import to_dict
from hmrl.envs import make_env
from hmrl.evaluation import evaluate
from hmrl.human import HMCDM_KEYS, add_human_transforms, store_executed_action
from hmrl.ltp import add_ltp
from hmrl.training.checkpoint import load_checkpoint, rng_state, save_checkpoint, set_rng_state
from hmrl.training.config import RunConfig
from hmrl.training.td3 import (
    REPLAY_KEYS,
    make_exploration_policy,
    make_replay_buffer,
    make_td3,
    td3_update,
)

__all__ = ["CHECKPOINT", "train"]

CHECKPOINT = "checkpoints/last.pt"

METRIC_FIELDS = (
    "frames", "updates", "episodes", "wall_s", "episode_return", "success_rate",
    "collision_rate", "timeout_rate", "q_mean", "q_max", "loss_qvalue", "loss_actor", "sigma",
    "env_frames_per_s", "updates_per_s", "eval_success_rate", "takeover_rate", "human_effort",
    "w_m",
)


class MetricsLog:
    """``metrics.csv`` (one row per log step) and, optionally, TensorBoard scalars."""

    def __init__(self, run_dir: Path, backend: str, append: bool) -> None:
        self.path = run_dir / "metrics.csv"
        fresh = not (append and self.path.exists())
        self._file = open(self.path, "w" if fresh else "a", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=METRIC_FIELDS)
        if fresh:
            self._writer.writeheader()
        self._tb = None
        if backend == "tensorboard":
            from torchrl.record.loggers import TensorboardLogger

            self._tb = TensorboardLogger(exp_name="tb", log_dir=str(run_dir))

    def write(self, row: dict) -> None:
        self._writer.writerow({k: row.get(k, "") for k in METRIC_FIELDS})
        self._file.flush()
        if self._tb is not None:
            for k, v in row.items():
                if k != "frames" and isinstance(v, (int, float)) and math.isfinite(v):
                    self._tb.log_scalar(k, v, step=row["frames"])

    def close(self) -> None:
        self._file.close()


def _make_train_env(cfg: RunConfig):
    """The standard env stack, the H-MCDM transforms when fusion is on, and episode returns.

    Returns the env and the w_m schedule (None without fusion)."""
    env_config = cfg.env
    if cfg.train.min_start_goal_distance is not None:
        env_config = dataclasses.replace(env_config, scenario=dataclasses.replace(
            env_config.scenario, min_start_goal_distance=cfg.train.min_start_goal_distance))
    env = make_env(cfg.train.num_robots, env_config, seed=cfg.seed)
    weight = None
    if cfg.fusion.mode != "none":
        weight = add_human_transforms(env, cfg.fusion, cfg.human, cfg.seed)
    add_ltp(env, cfg.ltp)  # LTPs during training too, when enabled (the paper: decision only)
    env.append_transform(RewardSum())
    return env, weight


def train(cfg: RunConfig, run_dir: str | Path) -> dict:
    """Train TD3 per ``cfg`` in ``run_dir`` (created); with ``cfg.resume`` continue from its
    last checkpoint. Returns the final summary (also written to ``summary.json``)."""
    run_dir = Path(run_dir)
    ckpt_path = run_dir / CHECKPOINT
    if ckpt_path.exists() and not cfg.resume:
        raise FileExistsError(f"{run_dir} already holds a checkpoint: pass resume=true to "
                              "continue it, or choose another run directory")
    if cfg.resume and not ckpt_path.exists():
        raise FileNotFoundError(f"resume=true but there is no checkpoint at {ckpt_path}")
    run_dir.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(cfg.train.torch_threads)
    torch.manual_seed(cfg.seed)
    np.random.seed(cfg.seed)  # noqa: NPY002 (libraries drawing from the global RNG)

    env, weight = _make_train_env(cfg)
    replay_keys = REPLAY_KEYS + (HMCDM_KEYS if weight is not None else ())
    action_spec = env.action_spec_unbatched
    td3 = make_td3(action_spec, cfg.model, cfg.algo,
                   state_dim=env.observation_spec["observation"].shape[-1])
    policy, noise = make_exploration_policy(td3.actor, action_spec, cfg.algo)
    buffer = make_replay_buffer(cfg.algo, scratch_dir=str(run_dir / "buffer"))

    counters = {"frames": 0, "episodes": 0, "wall_s": 0.0, "next_log": 0, "next_eval": 0,
                "next_ckpt": 0}
    if cfg.resume:
        state = load_checkpoint(ckpt_path)
        td3.load_state_dict(state["td3"])
        noise.load_state_dict(state["exploration"])
        counters.update(state["counters"])
        set_rng_state(state["rng"])
        env.base_env.set_rng_state(state["env_rng"])
        if state.get("buffer") and (run_dir / "buffer_dump").exists():
            buffer.loads(run_dir / "buffer_dump")
        print(f"resumed {run_dir} at frame {counters['frames']} "
              f"({td3.updates} updates, buffer {len(buffer)})")
    (run_dir / "config.json").write_text(json.dumps(to_dict(cfg), indent=2) + "\n")

    tc, algo = cfg.train, cfg.algo
    remaining = tc.total_frames - counters["frames"]
    if remaining <= 0:
        print(f"{run_dir}: already trained for {counters['frames']} frames")
        return _finish(cfg, run_dir, td3, counters)
    collector = Collector(
        env, policy, frames_per_batch=tc.frames_per_batch,
        total_frames=math.ceil(remaining / tc.frames_per_batch) * tc.frames_per_batch,
        init_random_frames=max(0, algo.init_random_frames - counters["frames"]),
        auto_register_policy_transforms=True,
        postproc=store_executed_action if weight is not None else None,
    )
    log = MetricsLog(run_dir, cfg.logger.backend, append=cfg.resume)
    bar = None
    if cfg.logger.progress_bar:
        from tqdm import tqdm

        bar = tqdm(total=tc.total_frames, initial=counters["frames"], unit="frame",
                   desc=cfg.name, dynamic_ncols=True)
    window = _Window()
    t_start = time.perf_counter() - counters["wall_s"]
    t_env = time.perf_counter()
    update_debt = 0.0
    try:
        for data in collector:
            env_time = time.perf_counter() - t_env
            frames = data.numel()
            counters["frames"] += frames
            buffer.extend(data.reshape(-1).select(*replay_keys))
            noise.step(frames)
            if weight is not None:
                weight.step(frames)
            window.add_episodes(data)
            window.add_human(data)
            t_learn = time.perf_counter()
            updates = 0
            # after a resume without a saved buffer, refill it before learning again
            warm = max(algo.batch_size, min(algo.init_random_frames, counters["frames"]))
            if counters["frames"] >= algo.init_random_frames and len(buffer) >= warm:
                update_debt += frames * algo.utd_ratio
                while update_debt >= 1:
                    window.add_update(td3_update(td3, buffer.sample(), algo.policy_delay))
                    update_debt -= 1
                    updates += 1
            learn_time = time.perf_counter() - t_learn
            window.add_time(frames, env_time, updates, learn_time)
            counters["wall_s"] = time.perf_counter() - t_start
            if bar is not None:
                bar.update(frames)
            if counters["frames"] >= counters["next_eval"] and tc.eval_every_frames and \
                    tc.eval_episodes:
                window.eval_success = _quick_eval(cfg, td3.actor)
                counters["next_eval"] = counters["frames"] + tc.eval_every_frames
            if counters["frames"] >= counters["next_log"]:
                row = window.flush(counters, td3, float(noise.sigma))
                log.write(row)
                if bar is not None:
                    bar.set_postfix(ret=f"{row['episode_return']:.1f}",
                                    succ=f"{row['success_rate']:.2f}", refresh=False)
                counters["next_log"] = counters["frames"] + tc.log_every_frames
            out_of_time = tc.max_wall_minutes and counters["wall_s"] > 60 * tc.max_wall_minutes
            if counters["frames"] >= counters["next_ckpt"] or out_of_time:
                _checkpoint(cfg, run_dir, td3, noise, counters, env, buffer)
                counters["next_ckpt"] = counters["frames"] + tc.checkpoint_every_frames
            enough = tc.max_episodes and counters["episodes"] + window.episodes >= tc.max_episodes
            if out_of_time:
                print(f"stopping: wall-clock budget of {tc.max_wall_minutes} min reached")
            if enough:
                print(f"stopping: {tc.max_episodes} episodes reached")
            if out_of_time or enough:
                break
            t_env = time.perf_counter()
        if window.frames:
            log.write(window.flush(counters, td3, float(noise.sigma)))
    finally:
        collector.shutdown()
        log.close()
        if bar is not None:
            bar.close()
    _checkpoint(cfg, run_dir, td3, noise, counters, env, buffer)
    return _finish(cfg, run_dir, td3, counters)


def _quick_eval(cfg: RunConfig, actor) -> float:
    k = cfg.train.eval_episodes
    result = evaluate(actor, cfg.env, epochs=1, episodes_per_epoch=k,
                      num_robots=min(k, cfg.eval.num_robots), seed=cfg.seed)
    return result.summary["success_rate"]


def _checkpoint(cfg, run_dir, td3, noise, counters, env, buffer) -> None:
    if cfg.train.save_buffer:
        buffer.dumps(run_dir / "buffer_dump")
    save_checkpoint(run_dir / CHECKPOINT, {
        "config": to_dict(cfg),
        "td3": td3.state_dict(),
        "exploration": noise.state_dict(),
        "counters": dict(counters),
        "rng": rng_state(),
        "env_rng": env.base_env.rng_state(),
        "buffer": cfg.train.save_buffer,
    })
    torch.save({"config": to_dict(cfg), "actor": td3.actor.state_dict(),
                "frames": counters["frames"]}, run_dir / "actor.pt")


def _finish(cfg, run_dir, td3, counters) -> dict:
    summary = {"name": cfg.name, "seed": cfg.seed, "frames": counters["frames"],
               "updates": td3.updates, "episodes": counters["episodes"],
               "wall_s": round(counters["wall_s"], 1)}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


class _Window:
    """Accumulates what happened since the last log row."""

    def __init__(self) -> None:
        self.reset()
        self.eval_success = float("nan")

    def reset(self) -> None:
        self.returns: list[float] = []
        self.outcomes = {"success": 0, "collision": 0, "timeout": 0}
        self.metrics: dict[str, list[float]] = {}
        self.frames = self.updates = 0
        self.env_time = self.learn_time = 0.0
        self.episodes = 0
        self.human_steps = self.active_steps = 0
        self.effort = self.w_m_sum = 0.0

    def add_human(self, data) -> None:
        """Takeover rate (share of steps with the human active) and effort (mean stick
        deflection (|v_h| + |omega_h|) / 2 in actor-space units over all steps)."""
        if ("human", "active") not in data.keys(True):
            return
        active = data["human", "active"][..., 0]
        a_h = data["human", "action"]
        stick = ((a_h[..., 0] + 1.0) / 2.0 + a_h[..., 1].abs()) / 2.0
        self.human_steps += active.numel()
        self.active_steps += int(active.sum())
        self.effort += float((stick * active).sum())
        self.w_m_sum += float(data["w_m"].sum())

    def add_episodes(self, data) -> None:
        done = data["next", "done"][..., 0]
        if done.any():
            self.returns += data["next", "episode_reward"][done][:, 0].tolist()
            for k in self.outcomes:
                self.outcomes[k] += int(data["next", "info", k][done].sum())
            self.episodes += int(done.sum())

    def add_update(self, metrics: dict) -> None:
        for k, v in metrics.items():
            self.metrics.setdefault(k, []).append(v)

    def add_time(self, frames, env_time, updates, learn_time) -> None:
        self.frames += frames
        self.updates += updates
        self.env_time += env_time
        self.learn_time += learn_time

    def flush(self, counters, td3, sigma: float) -> dict:
        counters["episodes"] += self.episodes
        n = max(1, sum(self.outcomes.values()))

        def mean(key, reduce=np.mean):
            values = self.metrics.get(key)
            return float(reduce(values)) if values else float("nan")

        row = {
            "frames": counters["frames"], "updates": td3.updates,
            "episodes": counters["episodes"], "wall_s": round(counters["wall_s"], 1),
            "episode_return": float(np.mean(self.returns)) if self.returns else float("nan"),
            "success_rate": self.outcomes["success"] / n,
            "collision_rate": self.outcomes["collision"] / n,
            "timeout_rate": self.outcomes["timeout"] / n,
            "q_mean": mean("q_mean"), "q_max": mean("q_max", np.max),
            "loss_qvalue": mean("loss_qvalue"), "loss_actor": mean("loss_actor"),
            "sigma": sigma,
            "env_frames_per_s": self.frames / self.env_time if self.env_time else float("nan"),
            "updates_per_s": self.updates / self.learn_time if self.learn_time else float("nan"),
            "eval_success_rate": self.eval_success,
        }
        if self.human_steps:
            row["takeover_rate"] = self.active_steps / self.human_steps
            row["human_effort"] = self.effort / self.human_steps
            row["w_m"] = self.w_m_sum / self.human_steps
        eval_success = self.eval_success
        self.reset()
        self.eval_success = eval_success
        return row
