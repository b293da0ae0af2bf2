"""Checkpoint files: digest-checked, never running pickled code, clear errors when damaged."""

import os

import numpy as np
import pytest
import torch

from hmrl.training.checkpoint import CheckpointError, load_checkpoint, save_checkpoint


def _state():
    return {"config": {"model": {"actor_widths": [4, 4]}}, "tensor": torch.arange(6.0),
            "array": np.linspace(0, 1, 5), "nested": {"ints": (1, 2), "rng": np.random.
                                                        default_rng(0).bit_generator.state}}


def test_round_trip_keeps_tensors_arrays_and_plain_data(tmp_path):
    path = save_checkpoint(tmp_path / "c.pt", _state())
    back = load_checkpoint(path)
    assert torch.equal(back["tensor"], torch.arange(6.0))
    np.testing.assert_array_equal(back["array"], np.linspace(0, 1, 5))
    assert back["nested"]["ints"] == (1, 2) and not (tmp_path / "c.pt.tmp").exists()


class _Payload:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


@pytest.mark.parametrize("wrapped", [False, True])
def test_a_file_that_would_run_code_is_refused_and_runs_nothing(tmp_path, wrapped):
    marker = tmp_path / "pwned"
    path = tmp_path / "actor.pt"
    if wrapped:  # inside hmrl's own format, with a valid digest
        save_checkpoint(path, {"config": {}, "actor": _Payload(marker)})
    else:  # a plain torch.save, as a foreign file would be
        torch.save({"config": {}, "actor": _Payload(marker)}, path)
    with pytest.raises(CheckpointError, match="system"):
        load_checkpoint(path)
    assert not marker.exists()


def test_checkpoints_of_the_earlier_format_still_load(tmp_path):
    torch.save({"config": {"x": 1}, "actor": {"w": torch.ones(2)}}, tmp_path / "old.pt")
    assert torch.equal(load_checkpoint(tmp_path / "old.pt")["actor"]["w"], torch.ones(2))


def test_buffer_dump_holds_only_the_filled_rows_and_resumes_the_write_order(tmp_path):
    from tensordict import TensorDict

    from hmrl.training.config import AlgoConfig
    from hmrl.training.td3 import dump_buffer, load_buffer, make_replay_buffer

    def rows(values):
        values = torch.as_tensor(values, dtype=torch.float32)
        return TensorDict({"observation": values[:, None].expand(-1, 24).clone(),
                           "next": {"reward": values[:, None]}}, [len(values)])

    small = AlgoConfig(buffer_size=8, buffer_storage="tensor")
    buffer = make_replay_buffer(small)
    buffer.extend(rows(range(13)))  # wrapped: the next write goes to row 5
    dump_buffer(buffer, tmp_path / "dump")
    restored = make_replay_buffer(small)
    load_buffer(restored, tmp_path / "dump")
    for b in (buffer, restored):
        b.extend(rows([99]))
    assert torch.equal(restored.storage[:8]["observation"], buffer.storage[:8]["observation"])
    assert restored.storage[:8]["next", "reward"].flatten().tolist() == \
        [8, 9, 10, 11, 12, 99, 6, 7]
    # a large, nearly empty buffer writes what it holds, not its capacity
    big = make_replay_buffer(AlgoConfig(buffer_size=1_000_000, buffer_storage="tensor"))
    big.extend(rows(range(40)))
    dump_buffer(big, tmp_path / "big")
    size = sum(f.stat().st_size for f in (tmp_path / "big").rglob("*") if f.is_file())
    assert size < 40 * 25 * 4 * 4  # 40 rows of 25 floats, with room for metadata
    with pytest.raises(ValueError, match="do not fit"):
        load_buffer(make_replay_buffer(AlgoConfig(buffer_size=4, buffer_storage="tensor")),
                    tmp_path / "big")
