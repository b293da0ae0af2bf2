"""The paper's evaluation protocol: E epochs x K episodes with the deterministic policy.

Evaluation scenario ``j`` is always ``source.sample(default_rng([EVAL_NAMESPACE, j]))``: the same
set for every model and every robot count, and disjoint from the training streams (those come
from ``SeedSequence(seed)`` with a plain integer seed). Episodes are batched over robots.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import statistics
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from hmrl.envs import EnvConfig, Scenario, make_scenario_source
from hmrl.metrics import stick_deflection
from hmrl.stack import build_stack

__all__ = ["EVAL_NAMESPACE", "TRACE_KEYS", "EvaluationResult", "EvaluationScenarios", "evaluate",
           "TracedPair", "evaluated_scenarios", "read_traced_pair", "read_traces", "run_episode",
           "write_traces"]

#: Mixed into every evaluation scenario's seed; training seeds never contain it.
EVAL_NAMESPACE = 0x45_56_41_4C  # "EVAL"

OUTCOMES = ("success", "collision", "timeout")


class EvaluationScenarios:
    """Hands out evaluation scenarios 0, 1, 2, ... in order, whichever robot asks."""

    def __init__(self, source, first_index: int = 0) -> None:
        self.source = source
        self.static = getattr(source, "static", False)
        self.next_index = first_index

    def sample(self, rng: np.random.Generator) -> Scenario:
        j = self.next_index
        self.next_index += 1
        scenario = self.source.sample(np.random.default_rng([EVAL_NAMESPACE, j]))
        return dataclasses.replace(scenario, index=j)


@dataclass
class EvaluationResult:
    """Per-episode rows (scenario order) and per-epoch summaries."""

    episodes: list[dict] = field(default_factory=list)
    epochs: list[dict] = field(default_factory=list)
    traces: list[dict] | None = None  # per episode (scenario order), with ``trace=True``

    @property
    def summary(self) -> dict:
        n = len(self.episodes)
        rates = [e["success_rate"] for e in self.epochs]
        count = {k: sum(ep["outcome"] == k for ep in self.episodes) for k in OUTCOMES}
        return {
            "episodes": n,
            "epochs": len(self.epochs),
            "success_rate": count["success"] / n,
            "collision_rate": count["collision"] / n,
            "timeout_rate": count["timeout"] / n,
            "success_rate_epoch_mean": statistics.fmean(rates),
            "success_rate_epoch_std": statistics.stdev(rates) if len(rates) > 1 else 0.0,
            "local_optimum_episodes": sum(ep["stuck"] for ep in self.episodes),
            "average_return": statistics.fmean(ep["return"] for ep in self.episodes),
            "average_steps": statistics.fmean(ep["steps"] for ep in self.episodes),
            **{key: statistics.fmean(ep[key] for ep in self.episodes)
               for key in ("takeover_rate", "human_steps", "human_effort", "ltp_share",
                           "ltp_human_share", "ltp_presses")
               if self.episodes and key in self.episodes[0]},
            **self._suite_summary(),
        }

    def _suite_summary(self) -> dict:
        eps = [ep for ep in self.episodes if "times_trapped" in ep]
        if not eps:
            return {}
        trapped = sum(ep["times_trapped"] for ep in eps)
        out = {"times_trapped": trapped,
               "times_trapped_per_100_episodes": 100.0 * trapped / len(eps),
               "circling_episodes": sum(bool(ep["circling"]) for ep in eps)}
        spls = [ep["spl"] for ep in eps if ep["spl"] != ""]
        if spls:
            out["spl"] = statistics.fmean(spls)
        times = [ep["time_to_goal"] for ep in eps if ep["time_to_goal"] != ""]
        out["mean_time_to_goal_s"] = statistics.fmean(times) if times else float("nan")
        return out

    def write(self, out_dir: str | Path) -> Path:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        for name, rows in (("episodes.csv", self.episodes), ("epochs.csv", self.epochs)):
            with open(out / name, "w", newline="") as f:
                writer = csv.DictWriter(f, fieldnames=list(rows[0]))
                writer.writeheader()
                writer.writerows(rows)
        (out / "summary.json").write_text(json.dumps(self.summary, indent=2) + "\n")
        if self.traces is not None:
            write_traces(self.traces, out / "traces.npz")
        return out


#: What a trace holds per step t = 0..T (T = the episode's steps; row 0 is the reset):
#: ``pose`` [T+1, 3] (world frame: x m, y m, yaw rad), ``target`` [T+1, 2] (world xy the
#: policy drove to: the LTP in force or the goal), ``engaged`` [T+1] (an LTP drove), ``stuck``
#: [T+1] (the local-optimum flag).
TRACE_KEYS = ("pose", "target", "engaged", "stuck")


def write_traces(traces: list[dict], path: str | Path) -> Path:
    """Episode traces (dicts of :data:`TRACE_KEYS` arrays) into one ``.npz``: the arrays of
    all episodes concatenated, plus ``offsets`` [E + 1] (episode e is rows
    ``offsets[e]:offsets[e + 1]``)."""
    lengths = [len(t["pose"]) for t in traces]
    arrays = {k: np.concatenate([t[k] for t in traces]) for k in TRACE_KEYS}
    np.savez_compressed(path, offsets=np.concatenate(([0], np.cumsum(lengths))), **arrays)
    return Path(path)


def read_traces(path: str | Path) -> list[dict]:
    """The episode traces of :func:`write_traces` (scenario order)."""
    with np.load(path) as data:
        missing = {"offsets", *TRACE_KEYS} - set(data.files)
        if missing:
            raise ValueError(f"{path} is not an hmrl trace file (missing {sorted(missing)})")
        off = data["offsets"]
        arrays = {k: data[k] for k in TRACE_KEYS}
    return [{k: v[off[e]:off[e + 1]] for k, v in arrays.items()} for e in range(len(off) - 1)]


def evaluated_scenarios(eval_dir: str | Path, count: int) -> list[Scenario]:
    """The first ``count`` scenarios an evaluation folder (an ``hmrl-eval`` / ``hmrl-bench``
    ``eval_<arena>`` folder with its ``eval_config.json``) ran, in episode order: its env's
    scenario source from its ``eval.first_scenario`` on, regenerated (arena, start, goal)."""
    from hmrl.config import from_dict
    from hmrl.training.config import RunConfig

    path = Path(eval_dir) / "eval_config.json"
    if not path.exists():
        raise FileNotFoundError(f"{path} missing: not an hmrl evaluation folder")
    run = from_dict(RunConfig, json.loads(path.read_text()))
    source = EvaluationScenarios(make_scenario_source(run.env.scenario), run.eval.first_scenario)
    return [source.sample(None) for _ in range(count)]


@dataclass
class TracedPair:
    """Two evaluations of the same episodes (:func:`read_traced_pair`): their
    ``episodes.csv`` rows and traces (episode order), the scenarios they ran and the env's
    collision distance (m)."""

    rows: list[dict]
    other_rows: list[dict]
    traces: list[dict]
    other_traces: list[dict]
    scenarios: list[Scenario]
    collision_distance: float


def read_traced_pair(eval_dir: str | Path, other_dir: str | Path) -> TracedPair:
    """Reads two ``eval_<arena>`` folders evaluated with ``eval.trace=true`` on the same
    scenarios (the first one's ``eval_config.json`` regenerates them); refuses, by name, a
    folder without traces and two folders with different episode counts."""
    from hmrl.reporting import read_csv

    eval_dir, other_dir = Path(eval_dir), Path(other_dir)
    for folder in (eval_dir, other_dir):
        if not (folder / "traces.npz").exists():
            raise FileNotFoundError(f"{folder}/traces.npz missing: evaluate with "
                                    f"eval.trace=true")
    rows, other_rows = read_csv(eval_dir / "episodes.csv"), read_csv(other_dir / "episodes.csv")
    if len(rows) != len(other_rows):
        raise ValueError(f"{eval_dir} and {other_dir} hold different episode counts")
    env = json.loads((eval_dir / "eval_config.json").read_text())["env"]
    return TracedPair(rows, other_rows, read_traces(eval_dir / "traces.npz"),
                      read_traces(other_dir / "traces.npz"),
                      evaluated_scenarios(eval_dir, len(rows)),
                      float(env["termination"]["collision_range"]))


def evaluate(
    policy: Callable[[TensorDictBase], TensorDictBase] | None,
    env_config: EnvConfig | None = None,
    epochs: int = 100,
    episodes_per_epoch: int = 50,
    num_robots: int = 25,
    seed: int = 0,
    progress: bool = False,
    fusion=None,
    human=None,
    ltp=None,
    first_scenario: int = 0,
    trace: bool = False,
    on_episode: Callable[[dict], None] | None = None,
) -> EvaluationResult:
    """Run ``epochs x episodes_per_epoch`` evaluation episodes of ``policy``.

    ``policy`` maps a TensorDict with ``"observation"`` (and the env's other keys) to one with
    ``"action"``; it runs under ``ExplorationType.DETERMINISTIC``; None for the Human strategy
    (``fusion.mode="human_only"``). ``seed`` seeds only the env
    noise (and the operator); the scenarios are fixed by their index. With ``fusion`` (a
    :class:`~hmrl.human.FusionConfig` whose mode is not ``none``) and ``human``, a human
    operator takes part as in training; episodes then also report the takeover rate. With
    ``ltp`` (an enabled :class:`~hmrl.ltp.LTPConfig`) local target points replace the goal the
    policy sees; episodes then report the share of steps an LTP drove and, with a human, the
    number of LTP choices the human made and the share of steps one was in force.
    ``first_scenario`` shifts the scenario indices (``first_scenario + j``): a range disjoint
    from the reported one (which starts at 0) for tuning. ``trace``: keep every episode's
    per-step poses and targets (:data:`TRACE_KEYS`) in ``EvaluationResult.traces``.
    ``on_episode`` is called with each episode's row as it finishes (in finishing order).
    """
    env_config = env_config or EnvConfig()
    total = epochs * episodes_per_epoch
    num_robots = min(num_robots, total)
    scenarios = EvaluationScenarios(make_scenario_source(env_config.scenario), first_scenario)
    with_human = fusion is not None and fusion.mode != "none"
    with_ltp = ltp is not None and ltp.enabled
    stack = build_stack(num_robots, env_config, seed, fusion=fusion if with_human else None,
                        human=human, ltp=ltp, scenario_source=scenarios)
    env = stack.env
    policy = stack.policy(policy)
    base = env.base_env
    rows: dict[int, dict] = {}
    ret = np.zeros(num_robots)
    path = np.zeros(num_robots)
    stuck = np.zeros(num_robots, dtype=bool)
    steps = np.zeros(num_robots, dtype=np.int64)
    active = np.zeros(num_robots, dtype=np.int64)
    effort = np.zeros(num_robots)  # the human's stick deflection, summed over the episode
    ltp_steps = np.zeros(num_robots, dtype=np.int64)  # an LTP drove
    ltp_human = np.zeros(num_robots, dtype=np.int64)  # a human LTP choice was in force
    ltp_presses = np.zeros(num_robots, dtype=np.int64)
    trapped = np.zeros(num_robots, dtype=np.int64)  # occurrences (runs of stuck steps)
    was_stuck = np.zeros(num_robots, dtype=bool)
    closest = np.full(num_robots, np.inf)  # m to the global goal
    dt = env_config.robot.dt
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, desc="evaluating", unit="ep")
    td = env.reset()
    traces: dict[int, dict] = {}
    steps_of: list[list] = [[] for _ in range(num_robots)]  # per robot: this episode's steps
    if trace:
        now = _trace_rows(td, with_ltp)
        for i in range(num_robots):
            steps_of[i].append({k: v[i] for k, v in now.items()})
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        while len(rows) < total:
            index = [s.index - first_scenario for s in base.scenarios]
            shortest = [s.path_length for s in base.scenarios]
            td = policy(td)
            out, td = env.step_and_maybe_reset(td)
            nxt = out["next"]
            ret += nxt["reward"][:, 0].double().numpy()
            step_xy = (nxt["pose"][:, :2] - out["pose"][:, :2]).double().numpy()
            path += np.hypot(step_xy[:, 0], step_xy[:, 1])
            stuck_now = nxt["info", "stuck"][:, 0].numpy()
            trapped += stuck_now & ~was_stuck
            was_stuck = stuck_now.copy()
            stuck |= stuck_now
            to_goal = (nxt["goal_xy"] - nxt["pose"][:, :2]).double().numpy()
            closest = np.minimum(closest, np.hypot(to_goal[:, 0], to_goal[:, 1]))
            steps += 1
            if with_human:
                on = out["human", "active"][:, 0].numpy()
                active += on
                effort += stick_deflection(out["human", "action"].double().numpy(), on)
            if with_ltp:
                ltp_steps += nxt["ltp", "engaged"][:, 0].numpy()
                ltp_human += nxt["ltp", "human"][:, 0].numpy()
                ltp_presses += nxt["ltp", "pressed"][:, 0].numpy()
            done = nxt["done"][:, 0].numpy()
            if trace:
                now = _trace_rows(nxt, with_ltp)
                after = _trace_rows(td, with_ltp) if done.any() else {}
                for i in range(num_robots):
                    steps_of[i].append({k: v[i] for k, v in now.items()})
            for i in np.flatnonzero(done):
                j = index[i]
                if trace:
                    if j < total:
                        traces[j] = {k: np.stack([r[k] for r in steps_of[i]])
                                     for k in TRACE_KEYS}
                    steps_of[i] = [{k: v[i] for k, v in after.items()}]  # next episode's reset
                if j < total:
                    outcome = next(k for k in OUTCOMES if bool(nxt["info", k][i]))
                    rows[j] = {"episode": j, "epoch": j // episodes_per_epoch,
                               "outcome": outcome, "stuck": bool(stuck[i]),
                               "steps": int(steps[i]), "return": round(float(ret[i]), 4),
                               "path_length": round(float(path[i]), 4)}
                    rows[j].update(_suite_columns(outcome, int(trapped[i]), float(closest[i]),
                                                  shortest[i], float(path[i]),
                                                  int(steps[i]) * dt))
                    if with_human:
                        rows[j]["takeover_rate"] = round(float(active[i] / steps[i]), 4)
                        rows[j]["human_steps"] = int(active[i])
                        rows[j]["human_effort"] = round(float(effort[i] / steps[i]), 4)
                    if with_ltp:
                        rows[j]["ltp_share"] = round(float(ltp_steps[i] / steps[i]), 4)
                        rows[j]["ltp_human_share"] = round(float(ltp_human[i] / steps[i]), 4)
                        rows[j]["ltp_presses"] = int(ltp_presses[i])
                    if on_episode is not None:
                        on_episode(rows[j])
                    if bar is not None:
                        bar.update(1)
                ret[i] = path[i] = 0.0
                stuck[i] = was_stuck[i] = False
                trapped[i], closest[i] = 0, np.inf
                steps[i] = active[i] = 0
                effort[i] = 0.0
                ltp_steps[i] = ltp_human[i] = ltp_presses[i] = 0
    if bar is not None:
        bar.close()
    env.close()
    episodes = [rows[j] for j in range(total)]
    return EvaluationResult(episodes, _epoch_rows(episodes, epochs),
                            [traces[j] for j in range(total)] if trace else None)


def _trace_rows(td: TensorDictBase, with_ltp: bool) -> dict:
    """This step's :data:`TRACE_KEYS` for every robot, as numpy arrays [N, ...]."""
    n = td.batch_size[0]
    return {"pose": td["pose"].double().numpy(),
            "target": (td["ltp", "selected"] if with_ltp else td["goal_xy"]).double().numpy(),
            "engaged": td["ltp", "engaged"][:, 0].numpy() if with_ltp
            else np.zeros(n, dtype=bool),
            "stuck": td["info", "stuck"][:, 0].numpy()}


def _suite_columns(outcome: str, trapped: int, closest: float, shortest: float | None,
                   driven: float, duration: float) -> dict:
    """The benchmark suite's per-episode columns (after the original ones)."""
    from hmrl.metrics import circling, spl

    return {"times_trapped": trapped, "min_goal_distance": round(closest, 4),
            "circling": circling(outcome, closest),
            "shortest_path": "" if shortest is None else round(shortest, 4),
            "spl": "" if shortest is None else round(spl(outcome == "success", shortest,
                                                          driven), 4),
            "time_to_goal": round(duration, 2) if outcome == "success" else ""}


def _epoch_rows(episodes: list[dict], epochs: int) -> list[dict]:
    out = []
    for e in range(epochs):
        eps = [ep for ep in episodes if ep["epoch"] == e]
        n = len(eps)
        out.append({
            "epoch": e,
            "episodes": n,
            "successes": sum(ep["outcome"] == "success" for ep in eps),
            "collisions": sum(ep["outcome"] == "collision" for ep in eps),
            "timeouts": sum(ep["outcome"] == "timeout" for ep in eps),
            "success_rate": sum(ep["outcome"] == "success" for ep in eps) / n,
            "average_reward": round(statistics.fmean(ep["return"] for ep in eps), 4),
            "local_optima": sum(ep["stuck"] for ep in eps),
        })
    return out


def run_episode(cfg, policy, scenario_index: int = 0) -> dict:
    """One episode of evaluation scenario ``scenario_index`` under a :class:`RunConfig` (its
    env, and its operator and LTPs when ``eval.with_human`` / ``ltp.enabled``), for figures.

    Returns ``arena``, ``goal``, ``poses`` ``[T + 1, 3]`` (world frame), ``ltps`` (the LTPs
    driven to, ``[K, 2]``, or None), ``outcome``, ``steps`` and ``presses`` (LTP key presses).
    """
    with_human = cfg.eval.with_human or cfg.fusion.mode == "human_only"
    stack = build_stack(1, cfg.env, cfg.seed, fusion=cfg.fusion if with_human else None,
                        human=cfg.human, ltp=cfg.ltp, scenario_source=EvaluationScenarios(
                            make_scenario_source(cfg.env.scenario), scenario_index))
    env, policy = stack.env, stack.policy(policy)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        out = env.rollout(cfg.env.termination.max_steps, policy, break_when_any_done=True)
    scenario = env.base_env.scenarios[0]
    nxt = out["next"][0]
    ltps, presses = None, 0
    if cfg.ltp.enabled:
        engaged = nxt["ltp", "engaged"][:, 0]
        ltps = np.unique(nxt["ltp", "selected"][engaged].numpy().round(3), axis=0)
        presses = int(nxt["ltp", "pressed"].sum())
    last = nxt["info"][-1]
    env.close()
    return {"arena": scenario.arena, "goal": scenario.goal,
            "poses": torch.cat((out["pose"][0, :1], nxt["pose"])).numpy(), "ltps": ltps,
            "outcome": next((k for k in OUTCOMES if bool(last[k])), "running"),
            "steps": out.shape[-1], "presses": presses}
