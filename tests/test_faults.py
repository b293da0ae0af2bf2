"""Fault injection: what survives which fault (the table of docs/training.md).

Kills: a run killed (SIGKILL, then Ctrl-C) at random moments and resumed each time ends where
an uninterrupted run ends (the same frame counter, w_m schedule, metrics rows and final
actor); SIGKILLs aimed inside the checkpoint write leave a whole checkpoint. Damaged files:
flipped bytes and truncated checkpoints, a damaged buffer dump, a killed write's leftovers.
Two writers: one run or evaluation folder, one writer."""

import csv
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from hmrl.cli import user_error_message
from hmrl.experiment import compose, evaluate_run
from hmrl.locks import LOCK_NAME, FolderBusyError, folder_lock
from hmrl.training import train
from hmrl.training.checkpoint import CheckpointError, load_checkpoint, save_checkpoint

ROOT = Path(__file__).resolve().parents[1]
RUN = ["experiment=hmcdm", "train=smoke", "train.total_frames=800", "model=small",
       "model.actor_widths=[32,32]", "model.critic_widths=[32,32]", "algo.batch_size=16",
       "algo.init_random_frames=80", "algo.buffer_size=10000", "train.save_buffer=true",
       "train.checkpoint_every_frames=100",
       "fusion.schedule=linear", "fusion.decay_frames=800", "logger.progress_bar=false"]
#: columns that measure the machine, not the run
TIMING = {"wall_s", "env_frames_per_s", "updates_per_s"}


def _rows(run_dir: Path) -> list[dict]:
    with open(run_dir / "metrics.csv", newline="") as f:
        return [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(f)]


def _actor(run_dir: Path) -> dict:
    return load_checkpoint(run_dir / "actor.pt")["actor"]


def _start(run_dir: Path, resume: bool) -> subprocess.Popen:
    code = "import sys; from hmrl.cli import train_main; sys.argv[0] = 'hmrl-train'; train_main()"
    args = [*RUN, f"hydra.run.dir={run_dir}", f"resume={str(resume).lower()}"]
    return subprocess.Popen([sys.executable, "-c", code, *args], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow  # three training subprocesses (~15-25 s): `make test-slow` (and CI) runs it
def test_killed_at_random_moments_then_resumed_ends_like_an_uninterrupted_run(tmp_path):
    reference = tmp_path / "uninterrupted"
    train(compose(RUN), reference)

    run_dir = tmp_path / "killed"
    rng = random.Random(0)
    ckpt = run_dir / "checkpoints" / "last.pt"
    frames_at_kill = []
    for attempt, sig in enumerate((signal.SIGKILL, signal.SIGINT)):
        proc = _start(run_dir, resume=attempt > 0)
        before = load_checkpoint(ckpt)["counters"]["frames"] if ckpt.exists() else -1
        deadline = time.monotonic() + 60
        while proc.poll() is None and time.monotonic() < deadline:  # wait for progress
            if ckpt.exists() and load_checkpoint(ckpt)["counters"]["frames"] > before:
                break
            time.sleep(0.05)
        # then kill at a random moment, soon enough (a training batch is ~0.1 s) that the
        # attempts of one checkpoint each cannot reach the end of the run
        time.sleep(rng.uniform(0.0, 0.1))
        if proc.poll() is None:
            os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=60)
        frames_at_kill.append(load_checkpoint(ckpt)["counters"]["frames"])
        if sig == signal.SIGINT:  # Ctrl-C: finish the batch, save, one line, exit 130
            assert proc.returncode == 130, err[-2000:]
            lines = [line for line in err.splitlines() if line.startswith("hmrl-train:")]
            assert len(lines) == 1 and "resume=true" in lines[0] and "Traceback" not in err
            assert f"frame {frames_at_kill[-1]}" in lines[0]
    final = _start(run_dir, resume=True)
    _, err = final.communicate(timeout=120)
    assert final.returncode == 0, err[-2000:]
    print("checkpoint frames at each kill:", frames_at_kill)
    assert frames_at_kill == sorted(frames_at_kill) and frames_at_kill[-1] < 800

    ours, theirs = load_checkpoint(ckpt), load_checkpoint(reference / "checkpoints" / "last.pt")
    assert ours["counters"]["frames"] == theirs["counters"]["frames"] == 800
    assert ours["counters"]["episodes"] == theirs["counters"]["episodes"]
    assert int(ours["policy"]["human.weight.frames"]) == 800  # the w_m schedule went on
    assert _rows(run_dir) == _rows(reference)  # neither lost nor duplicated, same values
    mine, ref = _actor(run_dir), _actor(reference)
    assert all(torch.equal(mine[k], ref[k]) for k in ref)


def test_resume_continues_the_w_m_schedule_and_memmap_buffer(tmp_path):
    # the two reproduced bugs: w_m restarted from 0 on resume; memmap + resume crashed
    base = [*RUN, "train.save_buffer=false", "algo.buffer_storage=memmap"]
    train(compose([*base, "train.total_frames=400", "fusion.decay_frames=1200"]), tmp_path)
    train(compose([*base, "train.total_frames=1040", "fusion.decay_frames=1200",
                   "resume=true"]), tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv", newline="")))
    frames = [int(r["frames"]) for r in rows]
    assert frames == sorted(set(frames))
    last = rows[-1]
    assert int(last["frames"]) == 1040
    # linear 0.5 -> 0.9 over 1200 frames: w_m at ~1000 frames is ~0.83, not ~0.67
    assert float(last["w_m"]) == pytest.approx(0.5 + 0.4 * 1020 / 1200, abs=0.03)



def test_a_damaged_buffer_dump_resumes_with_a_refilled_buffer(tmp_path):
    """A dump torn by a kill (its metadata empty) must not make the run unresumable."""
    import pytest

    def frames(n):
        return [x if not x.startswith("train.total_frames=") else f"train.total_frames={n}"
                for x in RUN]

    run_dir = tmp_path / "run"
    train(compose(frames(200)), run_dir)
    dumps = sorted(run_dir.glob("buffer_dump_*"))
    assert [d.name for d in dumps] == ["buffer_dump_200"]  # complete, no partial left
    for meta in dumps[0].rglob("*.json"):
        meta.write_text("")
    with pytest.warns(UserWarning, match="dump unreadable"):
        summary = train(compose([*frames(300), "resume=true"]), run_dir)
    assert summary["frames"] >= 300


def test_resume_refuses_changed_settings_in_one_line(tmp_path):
    import pytest

    from hmrl.config import ConfigError
    from hmrl.training.loop import config_changes

    small = [x if not x.startswith("train.total_frames=") else "train.total_frames=200"
             for x in RUN if x != "train.save_buffer=true"]
    run_dir = tmp_path / "run"
    train(compose(small), run_dir)
    config = (run_dir / "config.json").read_text()
    for change, named in (("algo.lr_actor=0.0005", "algo.lr_actor (0.001 -> 0.0005)"),
                          ("algo.gamma=0.9", "algo.gamma"),
                          ("model.actor_widths=[64,64]", "model.actor_widths"),
                          ("experiment=basic_drl", "name ('hmcdm' -> 'basic_drl')")):
        overrides = [*small, "resume=true", change]
        if change.startswith("experiment="):
            overrides = [change, *[x for x in overrides if not x.startswith("experiment=")]]
        with pytest.raises(ConfigError, match="differ from the checkpoint's") as err:
            train(compose(overrides), run_dir)
        assert named in str(err.value)
    assert (run_dir / "config.json").read_text() == config  # untouched by the refusals
    # budgets and threads may change: a longer run resumes
    assert train(compose([*small, "resume=true", "train.total_frames=300",
                          "train.torch_threads=1"]), run_dir)["frames"] >= 300
    assert config_changes({"a": {"b": 1}, "resume": False}, {"a": {"b": 2}, "resume": True}) \
        == ["a.b (1 -> 2)"]
    # a checkpoint from before train.save_eval_actors existed still resumes
    assert config_changes({"train": {"seed": 0}}, {"train": {"seed": 0,
                                                             "save_eval_actors": True}}) == []


def test_leftovers_of_a_killed_write_are_removed_when_the_run_resumes(tmp_path):
    small = [x if not x.startswith("train.total_frames=") else "train.total_frames=200"
             for x in RUN]
    run_dir = tmp_path / "run"
    train(compose(small), run_dir)
    leftovers = [run_dir / "checkpoints" / "last.pt.tmp", run_dir / "actor.pt.tmp"]
    for path in leftovers:
        path.write_bytes(b"half a checkpoint")
    (run_dir / "buffer_dump_300.partial").mkdir()
    longer = [x if not x.startswith("train.total_frames=") else "train.total_frames=300"
              for x in RUN]
    train(compose([*longer, "resume=true"]), run_dir)
    assert not any(p.exists() for p in leftovers)
    assert not list(run_dir.glob("*.partial"))


# ---------------------------------------------------------------- two writers
def test_a_held_folder_is_refused_and_released_after(tmp_path):
    with folder_lock(tmp_path / "run") as path:
        assert path.name == LOCK_NAME and path.read_text().strip().isdigit()
        with pytest.raises(FolderBusyError, match=r"in use by another hmrl process \(pid"):
            with folder_lock(tmp_path / "run"):
                pass
    with folder_lock(tmp_path / "run"):  # released when the block ends
        pass


def test_an_evaluation_into_a_busy_folder_fails_in_one_line(tmp_path):
    cfg = compose(["eval.scripted=gap_follower", "eval.epochs=1",
                   "eval.episodes_per_epoch=1"], config_name="eval")
    with folder_lock(tmp_path), pytest.raises(FolderBusyError) as err:
        evaluate_run(cfg, tmp_path)
    assert "in use by another hmrl process" in user_error_message(err.value)
    assert not (tmp_path / "summary.json").exists()  # nothing half-written by the loser


def test_a_training_into_a_busy_run_folder_is_refused(tmp_path):
    from hmrl.training import train

    cfg = compose(["train=smoke", "algo.init_random_frames=80"])
    with folder_lock(tmp_path / "run"), pytest.raises(FolderBusyError):
        train(cfg, tmp_path / "run")


# ---------------------------------------------------------------- checkpoint files
def test_flipped_bytes_and_empty_files_fail_by_name(tmp_path):
    path = save_checkpoint(tmp_path / "c.pt", {"w": torch.randn(20_000)})
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle:middle + 2000] = bytes(b ^ 0xFF for b in data[middle:middle + 2000])
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="damaged"):
        load_checkpoint(path)
    path.write_bytes(b"")
    with pytest.raises(CheckpointError, match="empty"):
        load_checkpoint(path)
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "missing.pt")


def test_kills_inside_the_checkpoint_write_keep_a_whole_checkpoint(tmp_path):
    """SIGKILL aimed at a process that does nothing but rewrite last.pt (5 MB, so a kill
    lands inside torch.save, the fsync or the rename): the file always loads whole."""
    import signal
    import time

    path = tmp_path / "last.pt"
    save_checkpoint(path, {"version": 0, "blob": torch.zeros(1)})
    rng = np.random.default_rng(0)
    for kill in range(5):
        pid = os.fork()
        if pid == 0:  # the child: rewrite forever, until killed; never back into pytest
            try:
                version = 1
                while True:
                    save_checkpoint(path, {"version": version,
                                           "blob": torch.randn(1_250_000)})
                    version += 1
            finally:
                os._exit(1)
        time.sleep(float(rng.uniform(0.02, 0.2)))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        state = load_checkpoint(path)  # whole: the digest matches
        assert isinstance(state["version"], int), kill
        assert state["version"] == 0 or state["blob"].shape == (1_250_000,)
