"""The lock a run folder is held by while a process runs it: an exclusive ``flock`` on its ``.lock`` file, so two
campaign processes (or SLURM tasks) never run one run twice, and a process that died holds no lock."""

import fcntl
import os
from contextlib import contextmanager


@contextmanager
def run_lock(run_dir):
    """Hold a test folder's exclusive lock (an ``flock`` on ``.lock`` in the folder) while the block runs.

    Parameters
    ----------
    run_dir : pathlib.Path
        Created if missing.

    Yields
    ------
    bool
        True when this process holds the lock; False when another process holds it (nothing is waited for).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with run_lock(folder) as held:
    ...     with run_lock(folder) as also_held:  # a second open file description, as another process has
    ...         held, also_held
    (True, False)
    """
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
