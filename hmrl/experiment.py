"""The experiment API: a run config from Hydra overrides, its env stack, its policy, its
evaluation. Every entry point (``hmrl-train``, ``hmrl-eval``, the demo, the console, the
scripts) goes through these functions; experiments differ only in ``conf/``.

    from hmrl.experiment import compose, evaluate_run
    cfg = compose(["experiment=ltp_drl", "eval.checkpoint=docs/results/hmcdm_300k_seed0/actor.pt",
                   "eval.epochs=1", "eval.episodes_per_epoch=10"])
    summary = evaluate_run(cfg, "outputs/eval/ltp_drl")
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path

from hmrl.stack import PHASES, Stack, build_stack, make_stack  # noqa: F401 (public here)

__all__ = ["CONF_DIR", "PHASES", "compose", "conf_dir", "evaluate_run", "load_policy",
           "make_stack", "run_config"]

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def conf_dir() -> str:
    """The ``conf/`` folder of this checkout (exits with a hint when it is missing)."""
    if not (CONF_DIR / "config.yaml").is_file():
        sys.exit(f"hmrl: the config folder {CONF_DIR} is missing; install hmrl from its "
                 "repository with `pip install -e .`")
    return str(CONF_DIR)


def run_config(cfg):
    """The validated :class:`~hmrl.training.RunConfig` of a composed Hydra config (errors
    name the option)."""
    from omegaconf import OmegaConf

    from hmrl.config import from_dict
    from hmrl.training.config import RunConfig

    plain = OmegaConf.to_container(cfg, resolve=True)
    plain.pop("experiment", None)
    plain.pop("bench", None)  # hmrl-bench's own section (hmrl.bench.BenchConfig)
    return from_dict(RunConfig, plain)


def compose(overrides: Sequence[str] = (), config_name: str = "config"):
    """``conf/<config_name>.yaml`` with Hydra ``overrides``, as a validated ``RunConfig``."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    if GlobalHydra.instance().is_initialized():  # inside a Hydra app or an open context
        return run_config(hydra_compose(config_name, overrides=list(overrides)))
    with initialize_config_dir(version_base="1.3", config_dir=conf_dir()):
        return run_config(hydra_compose(config_name, overrides=list(overrides)))


def load_policy(cfg):
    """The machine policy an evaluation or the console runs: None for the Human strategy
    (the operator drives), the scripted ``eval.scripted`` policy, or the actor of
    ``eval.checkpoint``."""
    if cfg.fusion.mode == "human_only":
        return None
    if cfg.eval.scripted == "gap_follower":
        from hmrl.policies import GapFollowerPolicy

        return GapFollowerPolicy()
    if not cfg.eval.checkpoint:
        raise ValueError("set eval.checkpoint=<actor.pt or checkpoints/last.pt> (or "
                         "eval.scripted=gap_follower, or experiment=human_only)")
    from hmrl.training.policy import load_actor

    return load_actor(cfg.eval.checkpoint)


#: JSON lines of the episodes an evaluation has finished so far (removed once it completes)
PARTIAL_EPISODES = "episodes.partial.jsonl"


def evaluate_run(cfg, out_dir: str | Path, progress: bool | None = None) -> dict:
    """Evaluate ``cfg``'s policy by its ``eval`` protocol and write ``episodes.csv``,
    ``epochs.csv``, ``summary.json`` and ``eval_config.json`` into ``eval.out_dir`` (when
    set) or ``out_dir``; while it runs, :data:`PARTIAL_EPISODES` holds the episodes finished
    so far (one JSON line each), so a killed evaluation keeps them. Returns the summary with
    the policy's name."""
    import torch

    from hmrl.config import to_dict
    from hmrl.evaluation import evaluate
    from hmrl.locks import folder_lock

    policy = load_policy(cfg)
    with_human = cfg.eval.with_human or cfg.fusion.mode == "human_only"
    target = Path(cfg.eval.out_dir) if cfg.eval.out_dir else Path(out_dir)
    threads = torch.get_num_threads()
    with folder_lock(target):  # one evaluation per output folder
        torch.set_num_threads(cfg.eval.torch_threads)
        # what produces these numbers (checkpoint, env noise seed, env/fusion/human/LTP)
        (target / "eval_config.json").write_text(json.dumps(to_dict(cfg), indent=2) + "\n")
        partial = target / PARTIAL_EPISODES  # finished episodes so far: a kill keeps them
        try:
            with open(partial, "w") as log:
                def finished(row: dict) -> None:
                    log.write(json.dumps(row) + "\n")
                    log.flush()

                result = evaluate(
                    policy, cfg.env, cfg.eval.epochs, cfg.eval.episodes_per_epoch,
                    cfg.eval.num_robots, seed=cfg.seed,
                    progress=cfg.logger.progress_bar if progress is None else progress,
                    fusion=cfg.fusion if with_human else None, human=cfg.human, ltp=cfg.ltp,
                    first_scenario=cfg.eval.first_scenario, trace=cfg.eval.trace,
                    on_episode=finished)
        finally:
            torch.set_num_threads(threads)
        result.write(target)
        partial.unlink()
    name = cfg.eval.scripted or cfg.eval.checkpoint or "operator alone"
    return {"policy": name, **result.summary}
