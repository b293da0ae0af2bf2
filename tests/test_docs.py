"""Docs cannot go stale: every ``hmrl-train`` / ``hmrl-eval`` / ``hmrl-bench`` command in a
```bash block of README.md and docs/*.md composes and validates as written (a sweep by its
first value of each list; shell variables and placeholders left out)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from hydra import initialize_config_dir

from hmrl.experiment import compose, conf_dir

ROOT = Path(__file__).resolve().parents[1]
CONFIG = {"train": "config", "eval": "eval", "bench": "bench"}


def documented_commands() -> list[tuple[str, str, list[str]]]:
    found = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for block in re.findall(r"```bash\n(.*?)```", path.read_text(), re.S):
            for line in block.replace("\\\n", " ").splitlines():
                line = line.split(" #")[0].split(";")[0].strip()
                hit = re.search(r"(?:^|\s|/)hmrl-(train|eval|bench)\s(.*)", line)
                if hit:
                    found.append((path.name, hit.group(1), _overrides(hit.group(2))))
    return found


def _overrides(text: str) -> list[str]:
    out = []
    for arg in shlex.split(text):
        if arg in ("-m", "...") or "$" in arg or "<" in arg or arg.startswith("hydra."):
            continue
        key, sep, value = arg.partition("=")
        out.append(f"{key}={value.split(',')[0]}" if sep and not value.startswith("[")
                   else arg)
    return out


@pytest.mark.slow  # ~8 s of Hydra composition: `make docs-check` (and CI) runs it
def test_every_documented_command_composes():
    commands = documented_commands()
    assert len(commands) > 50  # the parser still finds them
    failures = []
    with initialize_config_dir(version_base="1.3", config_dir=conf_dir()):
        for doc, tool, overrides in commands:
            try:
                compose(overrides, config_name=CONFIG[tool])
            except Exception as err:  # noqa: BLE001 (any failure is a stale doc)
                failures.append(f"{doc}: hmrl-{tool} {' '.join(overrides)}: "
                                f"{str(err).splitlines()[0]}")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("script", sorted(p.name for p in (ROOT / "scripts").glob("*.py")))
def test_documented_script_flags_exist(script):
    """Each ``--flag`` that the docs pass to ``scripts/<script>`` is one the script defines."""
    source = (ROOT / "scripts" / script).read_text()
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for block in re.findall(r"```bash\n(.*?)```", path.read_text(), re.S):
            for line in block.replace("\\\n", " ").splitlines():
                if f"scripts/{script}" not in line:
                    continue
                for flag in re.findall(r"\s(--[a-z][a-z-]*)", line.split(f"scripts/{script}")[1]):
                    assert f'"{flag}"' in source, f"{path.name}: {script} has no {flag}"


# ---------------------------------------------------------------- README commands, run
#: Appended to every README command of that tool: a few hundred frames, a few episodes.
TINY = {
    "train": ["train.total_frames=160", "train.frames_per_batch=40", "train.num_robots=2",
              "train.max_wall_minutes=0", "train.max_episodes=0", "train.eval_every_frames=0",
              "train.eval_every_minutes=0", "train.eval_at_frames=[]", "train.eval_episodes=0",
              "train.stop_at_eval_success=0", "train.checkpoint_every_frames=80",
              "algo.init_random_frames=80", "algo.buffer_size=1000", "logger.progress_bar=false"],
    "eval": ["eval.epochs=1", "eval.episodes_per_epoch=2", "eval.num_robots=2",
             "logger.progress_bar=false"],
    "bench": ["bench.episodes=2", "bench.epochs=1", "bench.trajectories=0",
              "eval.num_robots=2", "logger.progress_bar=false"],
}


def readme_command_lines() -> list[str]:
    """README.md's command lines (continuations joined, comments cut), in order."""
    lines = []
    for block in re.findall(r"```bash\n(.*?)```", (ROOT / "README.md").read_text(), re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split(" #")[0].strip()
            if line and not line.startswith("#"):
                lines.append(line)
    return lines


def tiny_argv(line: str, bin_dir: Path) -> list[str] | None:
    """The README line as an argv with tiny budgets; None for what needs a person or a
    window (make targets are what `make test` itself runs)."""
    args = shlex.split(line)
    tool = Path(args[0]).name
    if tool == "make" or (tool == "hmrl-teleop" and "--headless" not in args):
        return None
    if tool.startswith("hmrl-") and tool != "hmrl-teleop":
        kind = tool.removeprefix("hmrl-")
        rest = args[1:]
        if "-m" in rest:  # a sweep: the first two values of each list (one seed)
            rest = [_first_values(a, 1 if a.startswith("seed=") else 2) for a in rest]
        return [str(bin_dir / tool), *rest, *TINY[kind]]
    if tool == "hmrl-teleop":
        out = [str(bin_dir / tool)]
        for a in args[1:]:  # a short headless run, a committed policy for "..."
            out.append("docs/results/hmcdm_300k_seed0/actor.pt" if a == "..." else
                       "5" if out[-1] == "--steps" else a)
        return out
    if tool == "python" and args[1].startswith("scripts/"):
        argv = [str(bin_dir / "python"), str(ROOT / args[1]), *args[2:]]
        if args[1] == "scripts/evaluate_runs.py":
            argv += ["--epochs", "1", "--episodes", "2"]
        return argv
    raise AssertionError(f"README command of an unknown tool: {line}")


def _first_values(arg: str, k: int) -> str:
    key, sep, value = arg.partition("=")
    if not sep or value.startswith("["):
        return arg
    return f"{key}={','.join(value.split(',')[:k])}"


@pytest.mark.slow  # a few minutes of subprocesses: `make docs-check` (and CI) runs it
def test_every_readme_command_runs_with_tiny_budgets(tmp_path):
    """The new user's path, as written: each README command, in order, in a fresh folder
    (the committed policies it names copied into it without their evaluations, which the
    commands redo with tiny budgets; a folder of own maps), exits 0."""
    import os
    import shutil
    import subprocess
    import sys

    for run in ("docs/results/hmcdm_300k_seed0", "docs/results/suite/hmcdm_300k_seed0"):
        (tmp_path / run).mkdir(parents=True)
        for f in (ROOT / run).iterdir():
            if f.is_file():
                shutil.copy(f, tmp_path / run)
    (tmp_path / "my_maps").mkdir()
    shutil.copy(ROOT / "conf" / "maps" / "example_room.yaml", tmp_path / "my_maps")
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "OMP_NUM_THREADS": "1"}
    bin_dir = Path(sys.executable).parent
    ran, failures = 0, []
    for line in readme_command_lines():
        argv = tiny_argv(line, bin_dir)
        if argv is None:
            continue
        proc = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True,
                              timeout=900)
        ran += 1
        if proc.returncode != 0:
            tail = "\n    ".join((proc.stdout + proc.stderr).strip().splitlines()[-6:])
            failures.append(f"{line}\n  exit {proc.returncode}:\n    {tail}")
    assert ran >= 20, f"only {ran} README commands found"
    assert not failures, "\n".join(failures)
