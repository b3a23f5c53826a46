"""The one way odec runs shear tests: each in ``BASE/<key>/``, in parallel, resumable, never twice at once.

``odec shear``, ``odec demo``, `odec.shear.run.run_shear_series` and ``odec campaign run`` all run their tests
here. A test is a `RunSpec` (or anything with its fields, such as a campaign's planned run): its key, a label for
progress lines, its settings and grain shape. A test is done only when its outputs check out
(`RunFolder.read`: status, sentinel, nothing lost, a full shear history), never because a file exists. A test in
progress holds an exclusive lock on its folder (`odec.shear.locks.run_lock`), so two processes never run it
twice, and a test whose process died holds no lock and is simply not done. A folder whose record belongs to
another key is never taken for this test.
"""

import json
import os
import shutil
import threading
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_json_atomic
from ..errors import InputError, LiggghtsRunError, OdecError, ParseError
from ..liggghts.profile import LiggghtsProfile, interrupt_all_runs
from .folder import RECORD, RunFolder
from .locks import run_lock
from .run import run_shear_test
from .setup import derive
from .states import BUSY, DONE, FAILED, INTERRUPTED, PENDING, RUNNING, RunState

EARLIER_ATTEMPTS = "earlier_attempts.json"  # beside run.json: why earlier attempts of the test failed


@dataclass(frozen=True)
class RunSpec:
    """One test to run: its key (`odec.shear.setup.run_key`), a label for progress and messages, settings, grain
    shape and, for a clump read from a file, that file's text (kept beside the run)."""

    key: str
    label: str
    settings: object
    shape: object
    source_clump_text: str | None = None


def check_run(run, run_dir, *, lock_held=False):
    """The `RunState` of one test from what its folder holds (reads, never writes).

    Parameters
    ----------
    run : RunSpec or PlannedRun
        With ``key`` and ``label``.
    run_dir : path
        The test's folder.
    lock_held : bool, optional
        The caller holds the test's lock, so nobody else can be running it.

    Returns
    -------
    RunState
        Pending (no or unfinished folder), busy (locked by another process), done (with its result), or failed or
        interrupted (with the reason).
    """
    folder = RunFolder(run_dir)
    if not (folder.path / "run.json").exists():
        return RunState(run, PENDING)
    try:
        record = folder.record
    except (OSError, ValueError) as error:
        return RunState(run, FAILED, f"run.json unreadable: {error}")
    if record.get("key") != run.key:
        return RunState(run, FAILED, f"run.json belongs to run {record.get('key')!r}, not {run.key!r}")
    status = record.get("status")
    if status == "complete":
        try:
            result = folder.read(run.shape)
        except (LiggghtsRunError, ParseError, InputError, OSError, KeyError, ValueError) as error:
            return RunState(run, FAILED, f"outputs do not check out: {error}")
        return _done(run, result, record)
    if status in ("failed", "interrupted"):
        return RunState(run, status, record.get("failure") or status)
    if not lock_held:
        with run_lock(folder.path) as mine:
            if not mine:
                return RunState(run, RUNNING, "running in another process")
    if status == "running":
        return RunState(run, INTERRUPTED, "its process died while it ran")
    return RunState(run, PENDING)


def survey(runs, base):
    """The state of every test, each in ``base/<key>``.

    Parameters
    ----------
    runs : list of RunSpec or PlannedRun
    base : path

    Returns
    -------
    list of RunState
        In the order given.
    """
    return [check_run(run, Path(base) / run.key) for run in runs]


def execute_run(run, run_dir, *, profile=None, timeout=None, progress=None):
    """Run one test unless it is done or running elsewhere.

    A previous attempt's files are removed first, but a failed or interrupted one leaves its reason in
    ``earlier_attempts.json`` (kept across retries, oldest first); the test's LIGGGHTS outputs and results are written
    in place (``run.json`` and ``history.csv`` atomically).

    Parameters
    ----------
    run : RunSpec or PlannedRun
    run_dir : path
    profile : LiggghtsProfile, optional
        The binary and how to call it; found on the PATH by default.
    timeout : float, optional
        Seconds before the run is stopped and recorded as timed out.
    progress : callable, optional
        Called with each stage and progress line the run prints.

    Returns
    -------
    RunState
        Done (with its `ShearTestResult`), busy, failed or interrupted.
    """
    run_dir = Path(run_dir)
    with run_lock(run_dir) as mine:
        if not mine:
            return RunState(run, BUSY, "running in another process")
        state = check_run(run, run_dir, lock_held=True)
        if state.status == DONE:
            return state
        earlier = earlier_attempts(run_dir)
        if state.status in (FAILED, INTERRUPTED):
            earlier.append(_attempt_entry(run_dir, state))
        for child in run_dir.iterdir():
            if child.name not in (".lock", EARLIER_ATTEMPTS):
                shutil.rmtree(child) if child.is_dir() else child.unlink()
        if earlier:
            write_json_atomic(run_dir / EARLIER_ATTEMPTS, earlier)
        try:
            result = run_shear_test(run.settings, run.shape, run_dir, profile=profile, timeout=timeout,
                                    progress=progress, source_clump_text=run.source_clump_text)
        except LiggghtsRunError as error:
            status = INTERRUPTED if error.reason.startswith(("interrupted", "timed out")) else FAILED
            return RunState(run, status, error.reason)
        folder = RunFolder(run_dir)
        folder.update(campaign_label=run.label, attempt=uuid.uuid4().hex, finished_at=time.time())
        return _done(run, result, folder.record)


def earlier_attempts(run_dir):
    """The failed or interrupted attempts of a test before its current one, oldest first (``[]`` when none).

    Each is a dict with its ``status``, ``reason``, the ``last_step`` and LIGGGHTS ``seconds`` it reached, and
    ``ended_at`` (seconds since the epoch, the time its ``run.json`` was last written).

    Parameters
    ----------
    run_dir : path

    Returns
    -------
    list of dict
    """
    path = Path(run_dir) / EARLIER_ATTEMPTS
    if not path.exists():
        return []
    try:
        attempts = json.loads(path.read_text())
    except (OSError, ValueError):
        return []  # a torn file is history only: never a reason not to run the test
    return attempts if isinstance(attempts, list) else []


def _attempt_entry(run_dir, state):
    folder = RunFolder(run_dir)
    try:
        record = folder.record
        ended_at = (folder.path / RECORD).stat().st_mtime
    except (OSError, ValueError):
        record, ended_at = {}, None
    return {"status": state.status, "reason": state.reason, "last_step": record.get("last_step"),
            "seconds": record.get("seconds"), "ended_at": ended_at}


def _done(run, result, record):
    """The done state of a run read from its folder, with the LIGGGHTS seconds and MPI ranks its ``run.json``
    records (1 for folders written before odec recorded ranks)."""
    return RunState(run, DONE, result=result, liggghts_seconds=record.get("seconds"),
                    mpi_ranks=int(record.get("mpi_ranks", 1)))


def default_workers(profile=None):
    """Tests at once when none is asked for: one per core, or one per ``profile.ranks`` cores (at least 1).

    Parameters
    ----------
    profile : LiggghtsProfile, optional

    Returns
    -------
    int
    """
    return max(1, (os.cpu_count() or 1) // getattr(profile, "ranks", 1))


def estimated_cost(run):
    """Sub-sphere steps of a test's shearing stage (grains x sub-spheres per grain x shear steps).

    The longest tests start first, so that the last one does not run alone.

    Parameters
    ----------
    run : RunSpec or PlannedRun

    Returns
    -------
    float

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.series import series_specs
    >>> from odec.shear.settings import ShearSettings
    >>> [spec] = series_specs(ShearSettings(), [100], GrainShape.sphere())
    >>> estimated_cost(spec)  # 800 spheres, 65342 steps
    52273600.0
    """
    derived = derive(run.settings, run.shape)
    spheres = len(run.shape.radii) / len(run.shape.members)
    return run.settings.grains * spheres * derived.shear_steps


RUN_ORDERS = ("cost", "assembly")


def start_order(runs, order="cost"):
    """The order in which runs start: "cost", the costliest first (`estimated_cost`), so that the last one does not
    run alone; "assembly", assembly by assembly (all of assembly 1's, costliest first, then assembly 2's, ...; for
    a campaign's runs), so that a campaign stopped early holds whole envelopes of its first assemblies.

    Parameters
    ----------
    runs : list of RunSpec or PlannedRun
    order : {"cost", "assembly"}

    Returns
    -------
    list
    """
    if order not in RUN_ORDERS:
        raise InputError(f"run order must be one of {', '.join(RUN_ORDERS)}, got {order!r}")
    if order == "assembly":
        return sorted(runs, key=lambda run: (run.assembly, -estimated_cost(run)))
    return sorted(runs, key=estimated_cost, reverse=True)


def execute_all(runs, base, *, workers=None, profile=None, timeout=None, board=None, stream=None, name="odec",
                keep_order=False):
    """Run every test of ``runs`` that is not done (or running in another process), the longest first (or in the
    order given, with ``keep_order``).

    Each test runs in ``base/<key>``; ``workers`` LIGGGHTS processes run at once. Tests done before are read back,
    not run again. A test that fails does not stop the others; its state says why. Ctrl-C (or SIGTERM turned into
    KeyboardInterrupt) stops the running tests, which are recorded as interrupted, and is raised again.

    Parameters
    ----------
    runs : list of RunSpec or PlannedRun
    base : path
    workers : int, optional
        Tests at once (default: one per core, or one per ``profile.ranks`` cores).
    profile : LiggghtsProfile, optional
    timeout : float, optional
        Seconds per test.
    board : ProgressBoard, optional
        Progress lines (none when omitted).
    stream : file, optional
        Where failures are reported as they happen.
    name : str, optional
        The job's name in progress lines.
    keep_order : bool, optional
        Start the tests in the order of ``runs`` instead of the longest first.

    Returns
    -------
    list of RunState
        In the order given.
    """
    base = Path(base)
    profile = profile or LiggghtsProfile()
    states = {run.key: state for run, state in zip(runs, survey(runs, base))}
    todo = [run for run in runs if states[run.key].status not in (DONE, RUNNING)]
    if not keep_order:
        todo = start_order(todo)
    done = sum(state.status == DONE for state in states.values())
    if done and stream is not None:  # a command given again resumes: say so
        print(f"{name}: {done} of {len(runs)} tests already done in {base}, {len(todo)} to run", file=stream,
              flush=True)
    if board is not None:
        board.total_runs = len(todo)  # the board counts the tests this call runs
    if todo:
        for state in _run_local(todo, base, workers=workers, profile=profile, timeout=timeout, board=board,
                                stream=stream, name=name):
            states[state.run.key] = state
    return [states[run.key] for run in runs]


def _run_local(todo, base, *, workers, profile, timeout, board, stream, name):
    workers = workers or default_workers(profile)
    stop = threading.Event()

    def one(run, again):
        if again:  # another process ran it a moment ago: give it a second before looking again
            stop.wait(1.0)
        if stop.is_set():
            return RunState(run, FAILED, "did not start")
        callback = board.callback(run.label) if board else None
        try:
            state = execute_run(run, base / run.key, profile=profile, timeout=timeout, progress=callback)
        except OdecError as error:
            state = RunState(run, FAILED, str(error))
        if board and state.status != BUSY:
            board.finished(run.label, failed=state.status != DONE)
        return state

    results = []
    with ThreadPoolExecutor(max_workers=min(workers, len(todo))) as pool:
        # a run another process is running goes to the back of the queue, so that its worker takes the next run
        # rather than wait; once only such runs are left, each is looked at again every second until it ends
        futures = {pool.submit(one, run, False) for run in todo}
        try:
            while futures:
                finished, futures = wait(futures, timeout=1.0, return_when=FIRST_COMPLETED)
                for future in finished:
                    state = future.result()
                    if state.status == BUSY and not stop.is_set():
                        futures.add(pool.submit(one, state.run, True))
                        continue
                    results.append(state)
                    if state.status not in (DONE, BUSY) and stream is not None:
                        print(f"  {state.run.label}: {state.status}: {state.reason}", file=stream, flush=True)
        except KeyboardInterrupt:
            stop.set()
            for future in futures:
                future.cancel()
            stopped = interrupt_all_runs()
            if stream is not None:
                print(f"\n{name}: interrupted; {stopped} running run(s) stopped and marked interrupted, finished "
                      f"runs kept", file=stream, flush=True)
            raise
    return results
