"""One writer per output folder (hmrl.locks): training and evaluation refuse a busy folder."""

from __future__ import annotations

import pytest

from hmrl.cli import user_error_message
from hmrl.experiment import compose, evaluate_run
from hmrl.locks import LOCK_NAME, FolderBusyError, folder_lock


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
