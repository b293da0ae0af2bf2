"""Checkpoints: everything a killed run needs to continue where it stopped.

File format (``actor.pt`` and ``checkpoints/last.pt``): a ``torch.save`` of
``{"hmrl_checkpoint": 2, "sha256": <hex digest of payload>, "payload": <bytes>}``, where the
payload is the ``torch.save`` of the state. Loading checks the digest first (a damaged file
fails by name instead of giving a plausible garbage policy), and never runs pickled code:
both levels load with ``torch.load(weights_only=True)``; the payload may reference only the
types hmrl itself writes (:func:`safe_globals_for`). Files of the earlier format (a plain
``torch.save`` of the state) still load, under the same type check.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import io
import os
import random
from pathlib import Path

import numpy as np
import torch

__all__ = ["CheckpointError", "load_checkpoint", "rng_state", "safe_globals_for",
           "save_checkpoint", "set_rng_state"]

FORMAT = 2

#: what a checkpoint's pickle may reference besides plain data and tensors
_ALLOWED = {
    "numpy.ndarray", "numpy.dtype", "numpy._core.multiarray._reconstruct",
    "numpy.core.multiarray._reconstruct", "numpy._core.multiarray.scalar",
    "numpy.core.multiarray.scalar", "tensordict._td.TensorDict",
    "tensordict._reductions._make_td",
}
_ALLOWED_MODULES = ("numpy.dtypes",)  # numpy's dtype classes (Float64DType, ...)


class CheckpointError(ValueError):
    """A checkpoint that is damaged or references code hmrl does not write."""


def rng_state() -> dict:
    # numpy's legacy global RNG is saved too: third-party code (and torchrl) may draw from it
    return {"torch": torch.get_rng_state(), "numpy": np.random.get_state(),  # noqa: NPY002
            "python": random.getstate()}


def set_rng_state(state: dict) -> None:
    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])  # noqa: NPY002
    random.setstate(state["python"])


def save_checkpoint(path: str | Path, state: dict) -> Path:
    """Write ``state`` with its digest atomically (temp file, fsync, rename), so a kill
    mid-write keeps the previous file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    inner = io.BytesIO()
    torch.save(state, inner)
    payload = inner.getvalue()
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "wb") as f:
        torch.save({"hmrl_checkpoint": FORMAT, "sha256": hashlib.sha256(payload).hexdigest(),
                    "payload": payload}, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def _resolve(name: str):
    module, _, attr = name.rpartition(".")
    allowed = name in _ALLOWED or module in _ALLOWED_MODULES
    if not allowed and module.startswith("hmrl."):  # hmrl's own plain dataclasses
        obj = getattr(importlib.import_module(module), attr, None)
        if isinstance(obj, type) and dataclasses.is_dataclass(obj):
            return obj
    if not allowed:
        return None
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError):
        return None


def safe_globals_for(source) -> list:
    """The types and functions a checkpoint's pickle references, resolved, if each is one
    that hmrl writes (numpy arrays and dtypes, TensorDicts, hmrl's own dataclasses); raises
    :class:`CheckpointError` naming any other."""
    names = torch.serialization.get_unsafe_globals_in_checkpoint(source)
    resolved = {name: _resolve(name) for name in names}
    refused = sorted(name for name, obj in resolved.items() if obj is None)
    if refused:
        raise CheckpointError(f"refusing to load: it references {', '.join(refused)}, which "
                              "hmrl checkpoints never contain (a tampered or foreign file?)")
    # numpy arrays name their dtype class only inside the dtype's own state
    dtypes = [getattr(np.dtypes, n) for n in dir(np.dtypes) if n.endswith("DType")]
    return [*resolved.values(), *dtypes]


def _load_weights_only(source, what: str):
    """``torch.load(weights_only=True)`` allowing only what hmrl writes; any failure of a
    damaged or foreign file is a :class:`CheckpointError` naming ``what``."""
    try:
        if isinstance(source, io.BytesIO):
            source.seek(0)
        allowed = safe_globals_for(source)
        if isinstance(source, io.BytesIO):
            source.seek(0)
        with torch.serialization.safe_globals(allowed):
            return torch.load(source, map_location="cpu", weights_only=True)
    except CheckpointError:
        raise
    except Exception as err:  # zip, pickle or tensor errors of a damaged file
        raise CheckpointError(f"{what} is damaged or not a checkpoint: {err}") from err


def load_checkpoint(path: str | Path) -> dict:
    """The state saved by :func:`save_checkpoint` (digest checked, no pickled code run)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    if path.stat().st_size == 0:
        raise CheckpointError(f"{path} is empty (a write was interrupted?)")
    outer = _load_weights_only(str(path), str(path))
    if not (isinstance(outer, dict) and outer.get("hmrl_checkpoint") == FORMAT):
        return outer  # the earlier format: the state itself (types checked above)
    payload = outer["payload"]
    if hashlib.sha256(payload).hexdigest() != outer["sha256"]:
        raise CheckpointError(f"{path} is damaged: its content does not match its SHA-256 "
                              "digest")
    return _load_weights_only(io.BytesIO(payload), str(path))
