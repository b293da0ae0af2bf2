"""The training loop: a TorchRL ``Collector`` over the training stack, TD3 updates, logging,
periodic evaluation and checkpoints. One loop for every experiment; they differ in config.

The behaviour policy is ``stack.policy(RandomWarmup(actor + noise))``: with a human it fuses
a_m and a_h itself, so the collector stores the executed action (docs/hmcdm.md). A checkpoint
holds the ``state_dict`` of every stateful part (learner, behaviour policy with its warm-up,
noise, w_m schedule and operator, env stack with its episodes in progress, global RNGs,
cadences and the metrics window), so a resumed run continues exactly where it stopped.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torchrl.collectors import Collector

from hmrl.config import to_dict
from hmrl.envs.transforms import FAMILY_CODES
from hmrl.evaluation import evaluate
from hmrl.stack import make_stack
from hmrl.training.checkpoint import load_checkpoint, rng_state, save_checkpoint, set_rng_state
from hmrl.training.config import RunConfig
from hmrl.training.exploration import RandomWarmup
from hmrl.training.learner import Learner
from hmrl.training.td3 import dump_buffer, load_buffer

__all__ = ["CHECKPOINT", "TrainingInterrupted", "save_policy", "train"]

CHECKPOINT = "checkpoints/last.pt"
#: with ``algo.actor_average_frames`` > 0, ``evals.csv`` evaluates the averaged actor and this
#: file the trained one, on the same scenarios at the same frames
ONLINE_EVALS = "evals_online.csv"

METRIC_FIELDS = (
    "frames", "updates", "episodes", "wall_s", "episode_return", "success_rate",
    "collision_rate", "timeout_rate", "q_mean", "q_max", "loss_qvalue", "loss_actor", "sigma",
    "env_frames_per_s", "updates_per_s", "eval_success_rate", "takeover_rate", "human_effort",
    "w_m", "training_collisions", "loss_proxy", "loss_imitation",
)


#: ``evals.csv``: one row per periodic evaluation (``train_s``: training wall time, evaluations
#: excluded; ``eval_s``: the evaluations' own time so far)
#: ``training_collisions``, ``human_steps`` (robot-steps with the human in control) and
#: ``takeover_share`` (their share of the robot-steps with an operator bound; empty without
#: one) count the training episodes since the start of the run (a learning curve of cost)
EVAL_FIELDS = ("frames", "updates", "train_s", "eval_s", "episodes", "success_rate",
               "collision_rate", "timeout_rate", "training_collisions", "human_steps",
               "takeover_share")


class CsvLog:
    """A CSV file of ``fields`` that a resumed run continues after its first ``keep_rows``
    rows (rows written after the checkpoint are dropped: none lost or duplicated)."""

    def __init__(self, path: Path, fields: tuple[str, ...], keep_rows: int | None = None) -> None:
        self.path, self.fields = path, fields
        kept: list[dict] = []
        if keep_rows is not None and path.exists():
            with open(path, newline="") as f:
                kept = list(csv.DictReader(f))[:keep_rows]
        self._file = open(path, "w", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=fields)
        self._writer.writeheader()
        self._writer.writerows(kept)
        self._file.flush()
        self.rows = len(kept)

    def write(self, row: dict) -> None:
        self._writer.writerow({k: row.get(k, "") for k in self.fields})
        self._file.flush()
        self.rows += 1

    def close(self) -> None:
        self._file.close()


class MetricsLog(CsvLog):
    """``metrics.csv`` (one row per log step) and, optionally, TensorBoard scalars."""

    def __init__(self, run_dir: Path, backend: str, keep_rows: int | None = None,
                 families: tuple[str, ...] = ()) -> None:
        super().__init__(run_dir / "metrics.csv",
                         (*METRIC_FIELDS, *(f"success_rate/{f}" for f in families)), keep_rows)
        self._tb = None
        if backend == "tensorboard":
            from torchrl.record.loggers import TensorboardLogger

            self._tb = TensorboardLogger(exp_name="tb", log_dir=str(run_dir))

    def write(self, row: dict) -> None:
        super().write(row)
        if self._tb is not None:
            for k, v in row.items():
                if k != "frames" and isinstance(v, (int, float)) and math.isfinite(v):
                    self._tb.log_scalar(k, v, step=row["frames"])


class TrainingInterrupted(Exception):
    """SIGINT / SIGTERM during training: the batch in progress was finished and checkpointed;
    ``frames`` is where a ``resume=true`` run continues."""

    def __init__(self, run_dir: Path, frames: int, signal_name: str) -> None:
        super().__init__(f"{signal_name}: stopped at frame {frames}, checkpoint saved in "
                         f"{run_dir}")
        self.run_dir, self.frames, self.signal_name = run_dir, frames, signal_name


class _StopOnSignal:
    """While active, SIGINT and SIGTERM only ask the loop to stop after the current batch."""

    def __init__(self) -> None:
        self.requested: str | None = None
        self._previous: dict = {}

    def __enter__(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._ask)
        return self

    def _ask(self, signum, frame) -> None:
        import signal

        self.requested = signal.Signals(signum).name

    def __exit__(self, *exc) -> None:
        import signal

        for sig, handler in self._previous.items():
            signal.signal(sig, handler)


@dataclass
class Every:
    """A cadence in env frames (or in seconds of training time): due at the first check and
    then once ``period`` has passed since it last fired (``period <= 0``: never)."""

    period: float
    next: float = 0

    def due(self, now: float) -> bool:
        if self.period <= 0 or now < self.next:
            return False
        self.next = now + self.period
        return True


@dataclass
class AtFrames:
    """Due once the frame count reaches each of ``milestones`` (increasing); ``next`` is the
    index of the next milestone (what a checkpoint keeps)."""

    milestones: tuple[int, ...]
    next: int = 0

    def due(self, frames: int) -> bool:
        hit = False
        while self.next < len(self.milestones) and frames >= self.milestones[self.next]:
            self.next += 1
            hit = True
        return hit


class _Run:
    """What one training run is made of, built from its config (and its checkpoint)."""

    def __init__(self, cfg: RunConfig, run_dir: Path) -> None:
        self.cfg, self.run_dir = cfg, run_dir
        self.stack = make_stack(cfg, "train")
        env = self.stack.env
        self.learner = Learner(env.action_spec_unbatched,
                               env.observation_spec["observation"].shape[-1], cfg.model,
                               cfg.algo, scratch_dir=str(run_dir / "buffer"),
                               weight=self.stack.weight,
                               actor_freeze_frames=cfg.train.actor_freeze_frames)
        if cfg.train.init_from and not cfg.resume:  # a resume has its own state
            from hmrl.training.td3 import warm_start

            what = warm_start(self.learner.td3, load_checkpoint(cfg.train.init_from),
                              cfg.model, cfg.train.init_from)
            print(f"started from {cfg.train.init_from}: {what}")
        machine = RandomWarmup(self.learner.exploration, env.action_spec_unbatched,
                               cfg.algo.init_random_frames)
        sim = cfg.human.simulated
        if cfg.human.operator == "simulated" and sim.doubt_quantile > 0:
            from tensordict.nn import TensorDictSequential

            from hmrl.training.doubt import CriticDoubt

            # the operator may step in where the critics doubt the proposed action
            machine = TensorDictSequential(machine, CriticDoubt(self.learner.td3.loss,
                                                                sim.doubt_signal))
        self.policy = self.stack.policy(machine)
        tc = cfg.train
        # wall_s: since the start, evaluations included; eval_s: the periodic evaluations'
        # collisions: training episodes that ended in a collision, since the start;
        # human_steps / operator_steps: robot-steps with the human in control / with one bound
        self.counters = {"frames": 0, "episodes": 0, "wall_s": 0.0, "eval_s": 0.0,
                         "collisions": 0, "human_steps": 0, "operator_steps": 0}
        self.cadence = {"log": Every(tc.log_every_frames), "eval": Every(tc.eval_every_frames),
                        "eval_time": Every(60 * tc.eval_every_minutes),
                        "eval_at": AtFrames(tuple(tc.eval_at_frames)),
                        "checkpoint": Every(tc.checkpoint_every_frames)}
        self.window = _Window()
        self.metrics_rows: int | None = None
        self.eval_rows: int | None = None

    @property
    def train_s(self) -> float:
        """Training wall time (s): periodic evaluations excluded."""
        return self.counters["wall_s"] - self.counters["eval_s"]

    # ------------------------------------------------------------------ checkpoints
    def save(self, collector, metrics_rows: int, eval_rows: int) -> None:
        """Checkpoint: every part's ``state_dict`` and the collector's carrier (the env's
        next input, so the episodes in progress go on after a resume)."""
        cfg, run_dir = self.cfg, self.run_dir
        dump = None
        if cfg.train.save_buffer:
            dump = f"buffer_dump_{self.counters['frames']}"
            partial = run_dir / f"{dump}.partial"  # complete dumps only under their name
            shutil.rmtree(partial, ignore_errors=True)
            dump_buffer(self.learner.buffer, partial)
            if self.learner.human_buffer is not None:  # algo.objective=pvp
                dump_buffer(self.learner.human_buffer, partial / "human")
            shutil.rmtree(run_dir / dump, ignore_errors=True)
            partial.rename(run_dir / dump)
        save_checkpoint(run_dir / CHECKPOINT, {
            "config": to_dict(cfg),
            "counters": dict(self.counters),
            "cadence": {k: c.next for k, c in self.cadence.items()},
            "learner": self.learner.state_dict(),
            "policy": self.policy.state_dict(),
            "env": self.stack.state_dict(),
            "carrier": _carrier(collector).clone(),
            "window": copy.deepcopy(vars(self.window)),
            "metrics_rows": metrics_rows,
            "eval_rows": eval_rows,
            "rng": rng_state(),
            "buffer": dump,
        })
        for old in run_dir.glob("buffer_dump*"):  # older dumps belong to no checkpoint
            if old.name != dump:
                shutil.rmtree(old, ignore_errors=True)
        save_policy(run_dir, cfg, self.learner.deployed_actor, self.counters["frames"])

    def load(self, path: Path) -> dict:
        """Restore what lives outside the collector; returns the checkpoint for
        :meth:`restore_collector`."""
        state = load_checkpoint(path)
        self.learner.load_state_dict(state["learner"])
        self.counters.update(state["counters"])
        for k, c in self.cadence.items():
            c.next = state["cadence"].get(k, 0)
        vars(self.window).update(state["window"])
        self.metrics_rows = state["metrics_rows"]
        self.eval_rows = state.get("eval_rows", 0)
        dump = state.get("buffer")
        if dump and (self.run_dir / dump).exists():
            try:
                load_buffer(self.learner.buffer, self.run_dir / dump)
                if self.learner.human_buffer is not None:
                    load_buffer(self.learner.human_buffer, self.run_dir / dump / "human")
            except Exception as err:  # a damaged dump: start the buffer afresh, say so
                import warnings

                self.learner.buffer.empty()
                if self.learner.human_buffer is not None:
                    self.learner.human_buffer.empty()
                warnings.warn(f"{self.run_dir / dump}: replay buffer dump unreadable ({err}); "
                              "resuming with an empty buffer, refilled before learning",
                              stacklevel=2)
        print(f"resumed {self.run_dir} at frame {self.counters['frames']} "
              f"({self.learner.td3.updates} updates, buffer {len(self.learner.buffer)})")
        return state

    def restore_collector(self, collector, state: dict) -> None:
        """After the collector is built (it resets the env): the env's episodes, the policy's
        state and the carrier as they were at the checkpoint, then the global RNGs."""
        self.stack.load_state_dict(state["env"])
        self.policy.load_state_dict(state["policy"])
        _carrier(collector).update(state["carrier"])
        set_rng_state(state["rng"])


def _carrier(collector):
    """The env's next input that the collector carries between batches. TorchRL keeps it in a
    private attribute (its own resume starts new episodes); hmrl saves and restores it so a
    resumed run continues exactly (tests/test_faults.py fails if TorchRL changes it)."""
    return collector._carrier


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
    if cfg.train.total_frames <= cfg.algo.init_random_frames:
        from hmrl.config import ConfigError

        raise ConfigError(
            f"algo.init_random_frames ({cfg.algo.init_random_frames}) >= train.total_frames "
            f"({cfg.train.total_frames}): the run would make no gradient update; lower "
            "algo.init_random_frames (e.g. train=smoke algo.init_random_frames=200)")
    from hmrl.locks import folder_lock

    with folder_lock(run_dir):  # one training per run folder
        return _train(cfg, run_dir, ckpt_path)


#: options a resume may change: budgets, stopping rules, logging, threads, how often files
#: are written; everything else decides what is learned and must match the checkpoint's
RESUMABLE_CHANGES = ("resume", "train.total_frames", "train.max_wall_minutes",
                     "train.max_episodes", "train.stop_at_eval_success", "train.torch_threads",
                     "train.checkpoint_every_frames", "train.save_buffer",
                     "train.save_eval_actors", "logger.", "eval.")


def config_changes(saved: dict, current: dict, prefix: str = "") -> list[str]:
    """``key (saved -> current)`` for every leaf of two config dicts that differs, except
    :data:`RESUMABLE_CHANGES`."""
    changes = []
    for key in sorted(set(saved) | set(current)):
        name = f"{prefix}{key}"
        a, b = saved.get(key), current.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            changes += config_changes(a, b, f"{name}.")
        elif a != b and not any(name == r or (r.endswith(".") and name.startswith(r))
                                for r in RESUMABLE_CHANGES):
            changes.append(f"{name} ({a!r} -> {b!r})")
    return changes


def _check_resumable(cfg: RunConfig, ckpt_path: Path) -> None:
    from hmrl.config import ConfigError

    saved = load_checkpoint(ckpt_path).get("config")
    if saved is None:  # checkpoints written before configs were stored in them
        return
    changes = sorted(config_changes(saved, to_dict(cfg)),
                     key=lambda c: (c.split(" ")[0].count("."), c))  # top-level (name) first
    if changes:
        shown = ", ".join(changes[:4]) + (f" and {len(changes) - 4} more" if len(changes) > 4
                                          else "")
        raise ConfigError(f"resume=true with settings that differ from the checkpoint's: "
                          f"{shown}; resume with the run's own settings, or start a new run "
                          f"folder")


def _train(cfg: RunConfig, run_dir: Path, ckpt_path: Path) -> dict:
    if cfg.resume:
        _check_resumable(cfg, ckpt_path)
    # leftovers of a process killed mid-write (this one holds the folder's lock now)
    for stale in [*run_dir.glob("*.tmp"), *run_dir.glob("checkpoints/*.tmp")]:
        stale.unlink(missing_ok=True)
    for stale in run_dir.glob("buffer_dump_*.partial"):
        shutil.rmtree(stale, ignore_errors=True)
    torch.set_num_threads(cfg.train.torch_threads)
    torch.manual_seed(cfg.seed)
    np.random.seed(cfg.seed)  # noqa: NPY002 (libraries drawing from the global RNG)
    run = _Run(cfg, run_dir)
    state = run.load(ckpt_path) if cfg.resume else None
    (run_dir / "config.json").write_text(json.dumps(to_dict(cfg), indent=2) + "\n")
    tc = cfg.train
    remaining = tc.total_frames - run.counters["frames"]
    if remaining <= 0:
        print(f"{run_dir}: already trained for {run.counters['frames']} frames")
        return _finish(cfg, run_dir, run)
    collector = Collector(
        run.stack.env, run.policy, frames_per_batch=tc.frames_per_batch,
        total_frames=math.ceil(remaining / tc.frames_per_batch) * tc.frames_per_batch,
        auto_register_policy_transforms=True)
    if state is not None:
        run.restore_collector(collector, state)
    scenario = cfg.env.scenario
    log = MetricsLog(run_dir, cfg.logger.backend, keep_rows=run.metrics_rows,
                     families=tuple(sorted(scenario.mix)) if scenario.family == "mixed" else ())
    evals = CsvLog(run_dir / "evals.csv", EVAL_FIELDS, keep_rows=run.eval_rows)
    online_evals = None  # with an averaged actor, the trained one too, for the comparison
    if run.learner.actor_average is not None:
        online_evals = CsvLog(run_dir / ONLINE_EVALS, EVAL_FIELDS, keep_rows=run.eval_rows)
    bar = _progress_bar(cfg, run.counters["frames"])
    try:
        with _StopOnSignal() as stop:
            _collect_and_learn(run, collector, log, evals, bar, stop, online_evals)
    finally:
        collector.shutdown()
        log.close()
        evals.close()
        if online_evals is not None:
            online_evals.close()
        if bar is not None:
            bar.close()
    return _finish(cfg, run_dir, run)


def _collect_and_learn(run: _Run, collector, log: MetricsLog, evals: CsvLog, bar,
                       stop=None, online_evals: CsvLog | None = None) -> None:
    tc, learner, window, counters = run.cfg.train, run.learner, run.window, run.counters
    t_start = time.perf_counter() - counters["wall_s"]
    t_env = time.perf_counter()
    for data in collector:
        env_time = time.perf_counter() - t_env
        frames = learner.observe(data)
        counters["frames"] += frames
        count_training_costs(counters, data)
        window.add_episodes(data)
        window.add_human(data)
        t_learn = time.perf_counter()
        updates = learner.owed()
        for _ in range(updates):
            window.add_update(learner.update())
        window.add_time(frames, env_time, updates, time.perf_counter() - t_learn)
        counters["wall_s"] = time.perf_counter() - t_start
        if bar is not None:
            bar.update(frames)
        by_frames = tc.eval_episodes and run.cadence["eval"].due(counters["frames"])
        by_time = tc.eval_episodes and run.cadence["eval_time"].due(run.train_s)
        at_budget = tc.eval_episodes and run.cadence["eval_at"].due(counters["frames"])
        good_enough = False
        if by_frames or by_time or at_budget:
            success = _periodic_eval(run, evals, online_evals)
            counters["wall_s"] = time.perf_counter() - t_start
            good_enough = 0 < tc.stop_at_eval_success <= success
        if run.cadence["log"].due(counters["frames"]):
            _log_row(log, window, counters, learner, bar)
        out_of_time = tc.max_wall_minutes and run.train_s > 60 * tc.max_wall_minutes
        enough = tc.max_episodes and counters["episodes"] + window.episodes >= tc.max_episodes
        if run.cadence["checkpoint"].due(counters["frames"]) or out_of_time:
            run.save(collector, log.rows, evals.rows)
        if out_of_time:
            print(f"stopping: wall-clock budget of {tc.max_wall_minutes} min reached")
        if enough:
            print(f"stopping: {tc.max_episodes} episodes reached")
        if good_enough:
            print(f"stopping: evaluation success {run.window.eval_success:.2f} >= "
                  f"{tc.stop_at_eval_success}")
        if out_of_time or enough or good_enough:
            break
        if stop is not None and stop.requested:
            run.save(collector, log.rows, evals.rows)  # this batch is complete: nothing lost
            raise TrainingInterrupted(run.run_dir, counters["frames"], stop.requested)
        t_env = time.perf_counter()
    if window.frames:
        _log_row(log, window, counters, learner, bar)
    run.save(collector, log.rows, evals.rows)


def count_training_costs(counters: dict, data) -> None:
    """Add a collected batch's collisions (episodes whose last step has the env's
    ``collision`` flag), robot-steps with the human in control and robot-steps with an
    operator bound to the run's ``counters``."""
    done = data["next", "done"][..., 0]
    counters["collisions"] += int((data["next", "info", "collision"][..., 0] & done).sum())
    if ("human", "active") in data.keys(True):
        counters["human_steps"] += int(data["human", "active"].sum())
        counters["operator_steps"] += data["human", "active"].numel()


def _periodic_eval(run: _Run, evals: CsvLog, online_evals: CsvLog | None = None) -> float:
    """``train.eval_episodes`` deterministic episodes on fixed scenarios (``train.eval_seed``)
    with the deployed actor (and the run's LTPs, without a human); one row in ``evals.csv``,
    the success rate in the next log row. With ``online_evals`` (an averaged actor) the trained
    one is evaluated on the same episodes too (``evals_online.csv``), the global RNGs restored
    afterwards so that training goes on as without it.
    Its time counts in ``eval_s``, not in the training time."""
    cfg, counters, learner = run.cfg, run.counters, run.learner
    train_s, t0 = run.train_s, time.perf_counter()
    summary = _evaluate_actor(cfg, learner.deployed_actor)
    run.window.eval_success = summary["success_rate"]
    if cfg.train.save_eval_actors:
        save_policy(run.run_dir, cfg, learner.deployed_actor, counters["frames"],
                    name=f"actors/actor_{counters['frames']}.pt")
    online = None
    if online_evals is not None:
        rng = rng_state()
        online = _evaluate_actor(cfg, learner.actor)
        set_rng_state(rng)
    counters["eval_s"] += time.perf_counter() - t0
    row = {"frames": counters["frames"], "updates": learner.td3.updates,
           "train_s": round(train_s, 2), "eval_s": round(counters["eval_s"], 2),
           "episodes": cfg.train.eval_episodes,
           "training_collisions": counters["collisions"], "human_steps": counters["human_steps"],
           "takeover_share": (round(counters["human_steps"] / counters["operator_steps"], 4)
                              if counters["operator_steps"] else "")}
    evals.write({**row, **_outcome_rates(summary)})
    if online is not None:
        online_evals.write({**row, **_outcome_rates(online)})
    return summary["success_rate"]


def _evaluate_actor(cfg: RunConfig, actor: torch.nn.Module) -> dict:
    """The periodic evaluation's summary for ``actor``."""
    k = cfg.train.eval_episodes
    seed = cfg.seed if cfg.train.eval_seed is None else cfg.train.eval_seed
    return evaluate(actor, cfg.env, epochs=1, episodes_per_epoch=k,
                    num_robots=min(k, cfg.eval.num_robots), seed=seed, ltp=cfg.ltp,
                    first_scenario=cfg.train.eval_first_scenario).summary


def _outcome_rates(summary: dict) -> dict:
    return {f"{o}_rate": summary[f"{o}_rate"] for o in ("success", "collision", "timeout")}


def _log_row(log: MetricsLog, window, counters: dict, learner: Learner, bar) -> None:
    row = window.flush(counters, learner.td3, float(learner.noise.sigma))
    log.write(row)
    if bar is not None:
        per_family = {k.split("/")[1][:4]: f"{v:.2f}" for k, v in row.items()
                      if k.startswith("success_rate/")}
        bar.set_postfix(ret=f"{row['episode_return']:.1f}", succ=f"{row['success_rate']:.2f}",
                        **per_family, refresh=False)


def _progress_bar(cfg: RunConfig, initial: int):
    if not cfg.logger.progress_bar:
        return None
    from tqdm import tqdm

    return tqdm(total=cfg.train.total_frames, initial=initial, unit="frame", desc=cfg.name,
                dynamic_ncols=True)


def save_policy(run_dir: Path, cfg: RunConfig, actor: torch.nn.Module, frames: int,
                name: str = "actor.pt") -> Path:
    """``actor.pt`` (or ``name`` under ``run_dir``): the config and the actor's parameters
    (what evaluation loads), written atomically."""
    return save_checkpoint(Path(run_dir) / name, {
        "config": to_dict(cfg), "actor": actor.state_dict(), "frames": frames})


def write_summary(run_dir: Path, cfg: RunConfig, frames: int, updates: int, episodes: int,
                  wall_s: float) -> dict:
    summary = {"name": cfg.name, "seed": cfg.seed, "frames": frames, "updates": updates,
               "episodes": episodes, "wall_s": round(wall_s, 1)}
    (Path(run_dir) / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _finish(cfg, run_dir, run: _Run) -> dict:
    c = run.counters
    return write_summary(run_dir, cfg, c["frames"], run.learner.td3.updates, c["episodes"],
                         c["wall_s"])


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
        self.families: dict[str, tuple[int, int]] = {}  # family -> (episodes, successes)

    def add_human(self, data) -> None:
        """Takeover rate (share of steps with the human active) and effort (mean stick
        deflection (|v_h| + |omega_h|) / 2 in actor-space units over all steps)."""
        if ("human", "active") not in data.keys(True):
            return
        from hmrl.metrics import stick_deflection

        active = data["human", "active"][..., 0]
        self.human_steps += active.numel()
        self.active_steps += int(active.sum())
        self.effort += float(stick_deflection(data["human", "action"], active).sum())
        self.w_m_sum += float(data["w_m"].sum())

    def add_episodes(self, data) -> None:
        done = data["next", "done"][..., 0]
        if done.any():
            self.returns += data["next", "episode_reward"][done][:, 0].tolist()
            for k in self.outcomes:
                self.outcomes[k] += int(data["next", "info", k][done].sum())
            self.episodes += int(done.sum())
            if ("next", "info", "family") in data.keys(True):  # training on a mix
                codes = data["next", "info", "family"][done][:, 0].tolist()
                wins = data["next", "info", "success"][done][:, 0].tolist()
                for code, win in zip(codes, wins, strict=True):
                    name = FAMILY_CODES[code] if code >= 0 else "unknown"
                    n, s = self.families.get(name, (0, 0))
                    self.families[name] = (n + 1, s + int(win))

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
            "loss_proxy": mean("loss_proxy"), "loss_imitation": mean("loss_imitation"),
            "sigma": sigma,
            "env_frames_per_s": self.frames / self.env_time if self.env_time else float("nan"),
            "updates_per_s": self.updates / self.learn_time if self.learn_time else float("nan"),
            "eval_success_rate": self.eval_success,
            "training_collisions": counters["collisions"],
        }
        for name, (n, wins) in self.families.items():
            row[f"success_rate/{name}"] = wins / n
        if self.human_steps:
            row["takeover_rate"] = self.active_steps / self.human_steps
            row["human_effort"] = self.effort / self.human_steps
            row["w_m"] = self.w_m_sum / self.human_steps
        eval_success = self.eval_success
        self.reset()
        self.eval_success = eval_success
        return row
