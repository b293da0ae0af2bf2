"""Console entry points: ``hmrl-train``, ``hmrl-eval`` and ``hmrl-bench`` (Hydra apps over
``conf/``)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from hmrl.experiment import conf_dir, run_config  # noqa: F401 (run_config: public here too)


def run_suffix(overrides: str, limit: int = 80) -> str:
    """The part of a sweep job's folder name after the experiment's (``_<overrides>``; empty
    without overrides). Slashes become dashes (one folder per job); past ``limit``
    characters the list is cut and ends in ``~`` and 8 hex digits of its hash, so a sweep
    with many overrides stays under the file-name limit and distinct variants stay apart."""
    if not overrides:
        return ""
    text = overrides.replace("/", "-")
    if len(text) > limit:
        import hashlib

        text = f"{text[:limit - 9]}~{hashlib.sha1(overrides.encode()).hexdigest()[:8]}"
    return f"_{text}"


def _register_resolvers() -> None:
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver("hmrl_suffix"):
        OmegaConf.register_new_resolver("hmrl_suffix", run_suffix)


#: launcher option -> (the Hydra plugin module it needs, how to install it)
LAUNCHER_PLUGINS = {"ray": ("hydra_plugins.hydra_ray_launcher", 'pip install -e ".[ray]"'),
                    "slurm": ("hydra_plugins.hydra_submitit_launcher",
                              "pip install hydra-submitit-launcher")}


def missing_launcher(argv: list[str]) -> str | None:
    """The one-line message for a ``hydra/launcher=...`` whose plugin is not installed (Hydra
    itself ends in a RecursionError there), else None."""
    import importlib.util

    for arg in argv:
        key, _, value = arg.partition("=")
        if key.lstrip("+~") == "hydra/launcher" and value in LAUNCHER_PLUGINS:
            module, install = LAUNCHER_PLUGINS[value]
            if importlib.util.find_spec(module.split(".")[0]) is None or \
                    importlib.util.find_spec(module) is None:
                return f"hydra/launcher={value} needs Hydra's {value} launcher plugin: {install}"
    return None


def _hydra_main(task, config_name: str = "config"):
    import hydra

    _register_resolvers()
    problem = missing_launcher(sys.argv[1:])
    if problem:
        print(f"hmrl: {problem}", file=sys.stderr)
        raise SystemExit(2)

    @hydra.main(version_base="1.3", config_path=conf_dir(), config_name=config_name)
    def _main(cfg) -> None:
        import logging

        import torchrl  # noqa: F401  (it sets its logger's level when first imported)
        from hydra.core.hydra_config import HydraConfig

        logging.getLogger("torchrl").setLevel(logging.WARNING)  # its INFO lines: noise here
        from hydra.types import RunMode

        hydra_cfg = HydraConfig.get()
        out_dir = Path(hydra_cfg.runtime.output_dir)
        sweeping = hydra_cfg.mode == RunMode.MULTIRUN
        try:
            run = run_config(cfg)
            task(run, out_dir, cfg)
        except Exception as err:
            if not sweeping:
                _user_error(err)
                raise
            # a sweep keeps going: the other jobs' results stay, this job says why it failed
            import traceback

            out_dir.mkdir(parents=True, exist_ok=True)
            (out_dir / FAILED).write_text(
                f"overrides: {' '.join(hydra_cfg.overrides.task)}\n"
                f"error: {type(err).__name__}: {err}\n\n{traceback.format_exc()}")
            print(f"hmrl: job {hydra_cfg.job.num} ({' '.join(hydra_cfg.overrides.task)}) "
                  f"failed: {type(err).__name__}: {err}", file=sys.stderr)

    return _main


FAILED = "FAILED.txt"


def user_error_message(err: Exception) -> str | None:
    """The one-line message of a mistake in what the user asked for (config, missing or
    existing files, a bad map or checkpoint, an impossible scenario); None for anything else
    (a bug keeps its traceback). Shared by every entry point."""
    from hmrl.config import ConfigError
    from hmrl.envs import MapError, ScenarioError
    from hmrl.locks import FolderBusyError
    from hmrl.training.checkpoint import CheckpointError

    if isinstance(err, ConfigError):
        return f"invalid config: {err}"
    if isinstance(err, (FileNotFoundError, FileExistsError, MapError, ScenarioError,
                        CheckpointError, FolderBusyError)):
        return str(err)
    return None


def _user_error(err: Exception) -> None:
    """A user's mistake (:func:`user_error_message`): one line on stderr and exit code 2,
    unless HYDRA_FULL_ERROR=1 asks for the traceback."""
    import os

    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        return
    message = user_error_message(err)
    if message is None:
        return
    print(f"hmrl: {message} (HYDRA_FULL_ERROR=1 shows the traceback)", file=sys.stderr)
    sys.exit(2)


class SweepReport:
    """Hydra callback: at the end of a multirun, write ``sweep_report.json`` in the sweep dir
    (jobs run, jobs failed with their overrides and error) and print the failures."""

    def on_multirun_end(self, config, **kwargs) -> None:
        sweep = Path(config.hydra.sweep.dir)
        jobs = sorted({p.parent.parent for p in sweep.glob("**/.hydra/*/overrides.yaml")})
        failed = []
        for path in sorted(sweep.glob(f"**/{FAILED}")):
            lines = path.read_text().splitlines()
            failed.append({"job": str(path.parent), "overrides": lines[0][len("overrides: "):],
                           "error": lines[1][len("error: "):]})
        report = {"jobs": len(jobs), "failed": failed}
        sweep.mkdir(parents=True, exist_ok=True)
        (sweep / "sweep_report.json").write_text(json.dumps(report, indent=2) + "\n")
        if failed:
            print(f"hmrl: {len(failed)} of {len(jobs)} sweep jobs failed:", file=sys.stderr)
            for f in failed:
                print(f"  {f['job']} ({f['overrides']}): {f['error']}", file=sys.stderr)
            sys.exit(1)  # after every job ran and reported

    # the other Callback hooks are not needed
    def on_run_start(self, config, **kwargs) -> None: ...
    def on_run_end(self, config, **kwargs) -> None: ...
    def on_multirun_start(self, config, **kwargs) -> None: ...
    def on_job_start(self, config, **kwargs) -> None: ...
    def on_job_end(self, config, job_return, **kwargs) -> None: ...


def _train(run, out_dir: Path, raw=None) -> None:
    from hmrl.training import train
    from hmrl.training.loop import TrainingInterrupted

    try:
        print(json.dumps(train(run, out_dir)))
    except TrainingInterrupted as stop:
        from hydra.core.hydra_config import HydraConfig

        overrides = " ".join(o for o in HydraConfig.get().overrides.task
                             if not o.startswith("resume="))
        print(f"hmrl-train: {stop}; continue with: hmrl-train {overrides} "
              f"hydra.run.dir={out_dir} resume=true", file=sys.stderr)
        sys.exit(130)


def _evaluate(run, out_dir: Path, raw=None) -> None:
    from hmrl.experiment import evaluate_run

    try:
        summary = evaluate_run(run, out_dir)
    except ValueError as err:
        if "eval.checkpoint" in str(err):
            print(f"hmrl-eval: {err}", file=sys.stderr)
            sys.exit(2)
        raise
    print(json.dumps(summary))


def _bench(run, out_dir: Path, raw) -> None:
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import OmegaConf

    from hmrl.bench import BenchConfig, run_bench
    from hmrl.config import from_dict

    bench = from_dict(BenchConfig, OmegaConf.to_container(raw.bench, resolve=True), "bench")
    run_bench(list(HydraConfig.get().overrides.task), out_dir, bench,
              progress=run.logger.progress_bar)


def train_main() -> None:
    """``hmrl-train [experiment=basic_drl] [key=value ...]``"""
    _hydra_main(_train)()


def bench_main() -> None:
    """``hmrl-bench eval.checkpoint=PATH [experiment=...] [bench.episodes=200]``"""
    _hydra_main(_bench, "bench")()


def eval_main() -> None:
    """``hmrl-eval eval.checkpoint=PATH [env=...] [eval.epochs=E eval.episodes_per_epoch=K]``"""
    _hydra_main(_evaluate, "eval")()  # conf/eval.yaml: its own output folders
