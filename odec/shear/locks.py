"""The lock a run folder is held by while a process runs it: an exclusive ``flock`` on its ``.lock`` file, so two
campaign processes (or SLURM tasks) never run one run twice, and a process that died holds no lock."""

import fcntl
import os
from contextlib import contextmanager


@contextmanager
def run_lock(run_dir):
    """Hold the run's exclusive lock; yields False when another process holds it."""
    run_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(run_dir / ".lock", os.O_CREAT | os.O_RDWR, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
