"""Console entry points: ``hmrl-train`` and ``hmrl-eval`` (Hydra apps over ``conf/``)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def _conf_dir() -> str:
    if not (CONF_DIR / "config.yaml").is_file():
        sys.exit(f"hmrl: the config folder {CONF_DIR} is missing; install hmrl from its "
                 "repository with `pip install -e .`")
    return str(CONF_DIR)


def run_config(cfg) -> "RunConfig":  # noqa: F821, UP037 (imported lazily)
    """The validated :class:`RunConfig` of a composed Hydra config (errors name the option)."""
    from omegaconf import OmegaConf

    from hmrl.config import from_dict
    from hmrl.training import RunConfig

    plain = OmegaConf.to_container(cfg, resolve=True)
    plain.pop("experiment", None)
    return from_dict(RunConfig, plain)


def _hydra_main(task):
    import hydra

    @hydra.main(version_base="1.3", config_path=_conf_dir(), config_name="config")
    def _main(cfg) -> None:
        from hydra.core.hydra_config import HydraConfig

        from hmrl.config import ConfigError

        try:
            run = run_config(cfg)
        except ConfigError as err:
            sys.exit(f"hmrl: invalid config: {err}")
        task(run, Path(HydraConfig.get().runtime.output_dir))

    return _main


def _train(run, out_dir: Path) -> None:
    from hmrl.training import train

    print(json.dumps(train(run, out_dir)))


def _evaluate(run, out_dir: Path) -> None:
    from hmrl.evaluation import evaluate
    from hmrl.training.policy import load_actor

    human_only = run.fusion.mode == "human_only"
    if human_only:
        from hmrl.policies import ConstantPolicy

        actor = ConstantPolicy((-1.0, 0.0))  # a_m is ignored: the operator drives
    elif run.eval.scripted == "gap_follower":
        from hmrl.policies import GapFollowerPolicy

        actor = GapFollowerPolicy()
    elif not run.eval.checkpoint:
        sys.exit("hmrl-eval: set eval.checkpoint=<actor.pt or checkpoints/last.pt>")
    else:
        actor = load_actor(run.eval.checkpoint)
    with_human = human_only or run.eval.with_human
    result = evaluate(actor, run.env, run.eval.epochs, run.eval.episodes_per_epoch,
                      run.eval.num_robots, seed=run.seed, progress=run.logger.progress_bar,
                      fusion=run.fusion if with_human else None, human=run.human, ltp=run.ltp)
    target = Path(run.eval.out_dir) if run.eval.out_dir else out_dir
    result.write(target)
    policy = run.eval.scripted or run.eval.checkpoint or "operator alone"
    print(json.dumps({"policy": policy, **result.summary}))


def train_main() -> None:
    """``hmrl-train [experiment=basic_drl] [key=value ...]``"""
    _hydra_main(_train)()


def eval_main() -> None:
    """``hmrl-eval eval.checkpoint=PATH [env=...] [eval.epochs=E eval.episodes_per_epoch=K]``"""
    _hydra_main(_evaluate)()
