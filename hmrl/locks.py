"""One writer per output folder: an advisory lock file held while a run or an evaluation
writes there (``fcntl.flock``: released by the OS when the process ends, however it ends,
so a killed run never leaves a stale lock)."""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

__all__ = ["FolderBusyError", "LOCK_NAME", "folder_lock"]

LOCK_NAME = ".hmrl.lock"


class FolderBusyError(RuntimeError):
    """Another process is writing into the folder."""


@contextlib.contextmanager
def folder_lock(folder: str | Path) -> Iterator[Path]:
    """Hold ``folder/.hmrl.lock`` (the folder is created) for the ``with`` block; raise
    :class:`FolderBusyError` naming the holder's PID when another process holds it."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = path.read_text().strip() or "unknown"
            raise FolderBusyError(f"{folder} is in use by another hmrl process (pid {holder}); "
                                  "wait for it or choose another folder") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield path
    finally:
        os.close(fd)  # closing releases the lock
