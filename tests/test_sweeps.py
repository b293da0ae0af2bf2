"""Sweeps: launcher configs compose, a failing job leaves the others' results and says why,
and every trained run of a folder gets evaluated."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from .conftest import load_script
from .test_training import CONF, TINY

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("launcher, target", [
    ("local", "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"),
    ("slurm", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"),
    ("ray", "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"),
])
def test_launcher_configs_compose(launcher, target):
    if launcher == "ray":
        pytest.importorskip("hydra_plugins.hydra_ray_launcher",
                            reason="the Ray launcher is the optional extra hmrl[ray]")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=[f"hydra/launcher={launcher}",
                                           "experiment=hmcdm", "seed=1"],
                      return_hydra_config=True)
    assert cfg.hydra.launcher._target_ == target
    assert cfg.name == "hmcdm"


def test_default_launcher_is_local_joblib():
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")
    assert cfg.hydra.launcher.n_jobs == 2


def _run_cli(main, argv: list[str], monkeypatch, capsys, cwd: Path) -> tuple[int, str]:
    """An hmrl console script's ``main`` in this process (the console-script wrappers
    themselves run in a subprocess in tests/test_training.py): exit code and stderr."""
    monkeypatch.setattr(sys, "argv", argv)
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("RL_WARNINGS", "0")
    capsys.readouterr()
    try:
        main()
        code = 0
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else 1
    return code, capsys.readouterr().err


def test_a_failing_sweep_job_keeps_the_others_and_says_why(tmp_path, monkeypatch, capsys):
    from hmrl.cli import train_main

    sweep = tmp_path / "sweep"
    code, err = _run_cli(train_main, ["hmrl-train", "-m", *TINY, "algo.tau=0.005,7",
                                      "hydra/launcher=basic", f"hydra.sweep.dir={sweep}"],
                         monkeypatch, capsys, tmp_path)
    assert code == 1, err[-2000:]
    report = json.loads((sweep / "sweep_report.json").read_text())
    assert report["jobs"] == 2 and len(report["failed"]) == 1
    failed = report["failed"][0]
    assert "algo.tau=7" in failed["overrides"] and "tau" in failed["error"]
    ok = [d for d in sweep.iterdir() if d.is_dir() and not (d / "FAILED.txt").exists()]
    assert len(ok) == 1 and (ok[0] / "actor.pt").exists()
    assert "failed" in err and "algo.tau=7" in err


def test_evaluate_runs_covers_every_checkpoint_and_resumes(tmp_path, capsys):
    from hmrl.training import train
    from tests.test_training import compose_run

    # sweep folder names hold "=" and "," (the override grammar's): they must still evaluate
    for name in ("hmcdm_x,fusion.w_m=0.25_seed0", "basic_drl_x_seed1"):
        train(compose_run(*TINY, f"name={name.split(',')[0].removesuffix('_seed1')}"),
              tmp_path / name)
    evaluate_runs = load_script("evaluate_runs")  # in-process: the script's logic is under test
    args = [str(tmp_path), "--ltp", "--epochs", "1", "--episodes", "2", "eval.num_robots=2",
            "env.termination.max_steps=40"]
    assert evaluate_runs.main(args) == 0
    done = sorted(p.parent.parent.name for p in tmp_path.glob("*/eval_standard/summary.json"))
    variant = "hmcdm_x,fusion.w_m=0.25_seed0"
    assert done == ["basic_drl_x_seed1", variant, f"hmdrl_on_{variant}", f"ltp_drl_on_{variant}"]
    hmdrl = json.loads((tmp_path / f"hmdrl_on_{variant}/eval_standard/summary.json")
                       .read_text())
    assert "ltp_human_share" in hmdrl and hmdrl["episodes"] == 2
    # every run meets the same env noise (seed 0), whatever its training seed
    record = json.loads((tmp_path / "basic_drl_x_seed1/eval_standard/eval_config.json")
                        .read_text())
    assert record["seed"] == 0 and record["eval"]["checkpoint"].endswith("seed1/actor.pt")
    # each evaluation records the system it measures, so the report finds it by experiment
    from hmrl.reporting import load_evaluations, pair_labels

    records = load_evaluations(tmp_path)
    systems = {r.path.parent.name: r.experiment for r in records}
    assert systems[variant] == "hmcdm_x"  # the run's, not the evaluation's default experiment
    assert systems[f"ltp_drl_on_{variant}"] == "ltp_drl_on_hmcdm_x"
    assert pair_labels(records, "ltp_drl_on_hmcdm_x", "hmcdm_x") == \
        [("ltp_drl_on_hmcdm_x,fusion.w_m=0.25", "hmcdm_x,fusion.w_m=0.25")]
    capsys.readouterr()
    assert evaluate_runs.main(args) == 0
    assert capsys.readouterr().out.count("skip (done)") == 4
    # another protocol is not silently served by the earlier result
    bigger = [str(tmp_path), "--epochs", "1", "--episodes", "3", "eval.num_robots=2",
              "env.termination.max_steps=40"]  # the two plain runs, 3 episodes now
    assert evaluate_runs.main(bigger) == 0
    assert capsys.readouterr().out.count("redo (done with another protocol)") == 2
    summary = json.loads((tmp_path / "basic_drl_x_seed1/eval_standard/summary.json")
                         .read_text())
    assert summary["episodes"] == 3


ABLATIONS = sorted(p.stem for p in (CONF / "ablation").glob("*.yaml"))


@pytest.mark.slow  # ~20 s of Hydra composition over every swept value: `make test-slow` (and CI)
@pytest.mark.parametrize("ablation", ABLATIONS)
def test_every_ablation_composes_with_each_swept_value(ablation):
    """Each ablation's sweeper params name real options: every value composes and validates."""
    from omegaconf import OmegaConf

    from hmrl.cli import run_config

    primary = "eval" if ablation.startswith(("ltp", "sltp")) else "config"
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(primary, overrides=[f"+ablation={ablation}"], return_hydra_config=True)
        params = OmegaConf.to_container(cfg.hydra.sweeper.params)
        assert params, f"{ablation}: no hydra.sweeper.params"
        swept = {k: str(v).split(",") for k, v in params.items()}
        for key, values in swept.items():
            fixed = [f"{k}={v[0]}" for k, v in swept.items() if k != key]
            for value in values:
                run = run_config(compose(primary, overrides=[*fixed, f"{key}={value}"]))
                experiment = value if key == "experiment" else swept["experiment"][0]
                assert run.name == experiment  # the ablation's experiment was applied
                if key.count(".") == 1:  # a field: the value reached the run config
                    group, name = key.split(".")
                    got = getattr(getattr(run, group), name)
                    assert str(got) == value or float(got) == float(value), (key, got)


def test_hmrl_eval_writes_its_own_folders_in_the_report_layout(tmp_path, monkeypatch, capsys):
    """hmrl-eval never writes into a training run's folder; its multirun jobs land in
    <variant>_seed<k>/eval_<arena>/, which scripts/report.py reads."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("eval", overrides=["experiment=hmcdm"], return_hydra_config=True)
    assert cfg.hydra.run.dir.startswith("outputs/eval/")
    import re

    from omegaconf import OmegaConf

    from hmrl.cli import _register_resolvers

    _register_resolvers()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        dirs = [OmegaConf.to_container(compose("eval", overrides=["experiment=hmcdm"],
                                               return_hydra_config=True).hydra.run,
                                       resolve=True)["dir"] for _ in range(2)]
    # two evaluations started within the same second still get their own default folders
    assert re.search(r"_\d{8}-\d{6}-\d{6}$", dirs[0]) and dirs[0] != dirs[1]
    from hmrl.cli import eval_main

    sweep = tmp_path / "sweep"
    code, err = _run_cli(eval_main, [
        "hmrl-eval", "-m", "eval.scripted=gap_follower", "env=trap_field", "eval.epochs=1",
        "eval.episodes_per_epoch=2", "eval.num_robots=2", "env.termination.max_steps=40",
        "hydra/launcher=basic", f"hydra.sweep.dir={sweep}"], monkeypatch, capsys, tmp_path)
    assert code == 0, err[-2000:]
    (summary,) = sweep.glob("*/eval_trap_field/summary.json")
    label = "basic_drl_env.termination.max_steps=40,eval.scripted=gap_follower"
    assert summary.parent.parent.name == f"{label}_seed0"
    assert load_script("report").main(["--results", str(sweep)]) == 0
    episodes = json.loads(summary.read_text())["episodes"]
    assert f"| {label} | trap_field | 1 | {episodes} |" in capsys.readouterr().out


def _subset_differences(committed, composed, path=""):
    """Keys of ``committed`` whose value differs in ``composed`` (keys added later ignored)."""
    if isinstance(committed, dict):
        return [d for k, v in committed.items()
                for d in _subset_differences(v, composed.get(k), f"{path}.{k}")]
    return [] if committed == composed else [f"{path}: {committed!r} != {composed!r}"]


COMMITTED_RUNS = sorted(p.parent.name for p in (ROOT / "docs/results").glob("*_seed*/config.json")
                        if p.parent.name.rsplit("_seed", 1)[0] in
                        ("basic_drl_300k", "hmcdm_300k", "model_100ep", "model_500ep",
                         "basic_drl_300k_mixed", "hmcdm_300k_mixed"))


@pytest.mark.parametrize("run", COMMITTED_RUNS)
def test_committed_runs_are_what_their_experiment_config_trains(run):
    """docs/results.md says `hmrl-train -m experiment=<label> seed=k` reproduces these runs:
    the composed config must match the one each committed run recorded (except the name the
    run was given, the progress bar, torch's thread count (speed only: model_100ep seed 0 ran
    with 2), and fields added to the config later)."""
    from hmrl.cli import run_config
    from hmrl.config import to_dict

    label, seed = run.rsplit("_seed", 1)
    committed = json.loads((ROOT / "docs/results" / run / "config.json").read_text())
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        composed = to_dict(run_config(compose("config", overrides=[f"experiment={label}",
                                                                     f"seed={seed}"])))
    for key in ("name", "logger"):
        committed.pop(key)
    committed["train"].pop("torch_threads")
    if committed["ltp"] == "none":  # recorded before the LTP config existed: LTPs off
        committed["ltp"] = {"enabled": False}
    assert _subset_differences(committed, composed) == []


def test_evaluate_runs_claims_each_evaluation_for_one_process(tmp_path):
    mod = load_script("evaluate_runs")
    out = tmp_path / "run_seed0" / "eval_standard"
    lock = mod.claim(out)
    assert lock is not None and mod.claim(out) is None  # held: nobody else takes it
    lock.release()
    # another process holds it; once that process dies (killed mid-evaluation), it is free
    code = ("import sys, time, filelock; held = filelock.FileLock(sys.argv[1]); held.acquire(); "
            "print('held', flush=True); time.sleep(60)")
    holder = subprocess.Popen([sys.executable, "-c", code, str(out / mod.CLAIM)],
                              stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    assert mod.claim(out) is None
    holder.kill()
    holder.wait(10)
    lock = mod.claim(out)
    assert lock is not None
    lock.release()


def test_evaluate_runs_does_not_pass_off_evaluations_left_to_another_copy(tmp_path, capsys):
    mod = load_script("evaluate_runs")
    (tmp_path / "run_seed0").mkdir()
    (tmp_path / "run_seed0" / "actor.pt").write_bytes(b"")  # never loaded: the job is held
    held = mod.claim(tmp_path / "run_seed0" / "eval_standard")
    try:
        assert mod.main([str(tmp_path)]) == 3  # not 0: nothing was finished here
    finally:
        held.release()
    assert "1 evaluation(s) still with another evaluate_runs.py" in capsys.readouterr().err


def test_a_launcher_without_its_plugin_is_one_line(monkeypatch):
    """Hydra itself recurses to a RecursionError when a launcher's plugin is missing."""
    import hmrl.cli as cli

    monkeypatch.setitem(cli.LAUNCHER_PLUGINS, "ray",
                        ("hydra_plugins.not_installed_launcher", "pip install it"))
    assert cli.missing_launcher(["seed=0,1", "hydra/launcher=ray"]) == \
        "hydra/launcher=ray needs Hydra's ray launcher plugin: pip install it"
    assert cli.missing_launcher(["hydra/launcher=joblib"]) is None  # installed with hmrl
    assert cli.missing_launcher(["hydra/launcher=slurm"]) is None


def test_sweep_folder_suffix_stays_a_short_single_name():
    from hmrl.cli import run_suffix

    assert run_suffix("") == ""
    assert run_suffix("fusion.w_m=0.25") == "_fusion.w_m=0.25"
    assert run_suffix("human.replay_file=logs/a.jsonl") == "_human.replay_file=logs-a.jsonl"
    many = ",".join(f"train.option_{i}={i}" for i in range(30))  # was: OSError name too long
    short = run_suffix(many)
    assert len(short) == 81 and "/" not in short and short.startswith("_train.option_0=0,")
    assert run_suffix(many) == short  # the same for every seed of the variant
    assert run_suffix(many.replace("=29", "=30")) != short  # variants stay apart
