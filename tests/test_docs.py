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
