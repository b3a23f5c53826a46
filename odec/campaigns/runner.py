"""Running a campaign: each run in ``OUT/runs/<key>/``, locally in parallel or on SLURM, resumable.

A run is done only when its outputs check out (`odec.shear.run.read_shear_test`: status, sentinel, nothing
lost, a full shear history), never because a file exists. A run in progress holds an exclusive ``flock`` on its
``.lock`` file, so two campaign processes (or SLURM jobs) never run it twice, and a run whose process died holds no
lock and is simply not done. LIGGGHTS is started so that it dies with the process that started it.
"""

import io
import json
import os
import shutil
import sys
import threading
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

from ..atomic import write_json_atomic, write_text_atomic
from ..errors import InputError, LiggghtsRunError, OdecError, ParseError
from ..shear.folder import RunFolder
from .locks import run_lock
from .states import BUSY, DONE, FAILED, INTERRUPTED, PENDING, RUNNING, RunState  # noqa: F401 (importable here)
from .workspace import write_workspace
from ..shear.run import read_shear_test, run_shear_test
from ..shear.setup import derive
from ..liggghts.profile import LiggghtsProfile, ProgressBoard, interrupt_all_runs
from .plan import plan_campaign
from .spec import load_campaign

def runs_dir(campaign):
    return Path(campaign.output) / "runs"


def check_run(run, run_dir, *, lock_held=False):
    """The `RunState` of one run from what its directory holds (reads, never writes).

    ``lock_held``: the caller holds the run's lock, so nobody else can be running it."""

    record_path = run_dir / "run.json"
    if not record_path.exists():
        return RunState(run, PENDING)
    try:
        record = json.loads(record_path.read_text())
    except (OSError, ValueError) as error:
        return RunState(run, FAILED, f"run.json unreadable: {error}")
    if record.get("key") != run.key:
        return RunState(run, FAILED, f"run.json belongs to run {record.get('key')!r}, not {run.key!r}")
    status = record.get("status")
    if status == "complete":
        try:
            result = read_shear_test(run_dir, run.shape)
        except (LiggghtsRunError, ParseError, InputError, OSError, KeyError, ValueError) as error:
            return RunState(run, FAILED, f"outputs do not check out: {error}")
        return RunState(run, DONE, result=result, liggghts_seconds=record.get("seconds"))
    if status in ("failed", "interrupted"):
        return RunState(run, status, record.get("failure") or status)
    if not lock_held:
        with run_lock(run_dir) as mine:
            if not mine:
                return RunState(run, RUNNING, "running in another process")
    if status == "running":
        return RunState(run, INTERRUPTED, "its process died while it ran")
    return RunState(run, PENDING)


def survey(campaign, runs):
    """The state of every run."""
    base = runs_dir(campaign)
    return [check_run(run, base / run.key) for run in runs]


def execute_run(run, run_dir, *, profile=None, timeout=None, progress=None):
    """Run one planned run unless it is done or running elsewhere; returns its `RunState`.

    A previous attempt's files are removed first; the run's LIGGGHTS outputs and results are written in place
    (``run.json`` and ``history.csv`` atomically).
    """

    run_dir = Path(run_dir)
    with run_lock(run_dir) as mine:
        if not mine:
            return RunState(run, BUSY, "running in another process")
        state = check_run(run, run_dir, lock_held=True)
        if state.status == DONE:
            return state
        for child in run_dir.iterdir():
            if child.name != ".lock":
                shutil.rmtree(child) if child.is_dir() else child.unlink()
        try:
            result = run_shear_test(run.settings, run.shape, run_dir, profile=profile, timeout=timeout,
                                    progress=progress, source_clump_text=run.source_clump_text)
        except LiggghtsRunError as error:
            status = INTERRUPTED if error.reason.startswith(("interrupted", "timed out")) else FAILED
            return RunState(run, status, error.reason)
        folder = RunFolder(run_dir)
        folder.update(campaign_label=run.label, attempt=uuid.uuid4().hex, finished_at=time.time())
        return RunState(run, DONE, result=result, liggghts_seconds=folder.record.get("seconds"))


RESULT_COLUMNS = ("label", "material", "dimension", "sigma_kpa", "assembly", "seed", "key", "shape")


def results_table(states):
    """One row per finished run (planned fields, then the shear test's results), in plan order."""
    import pandas as pd

    rows = []
    for state in states:
        if state.status != DONE:
            continue
        row = {k: v for k, v in state.run.describe().items() if k in RESULT_COLUMNS}
        row.update({k: v for k, v in state.result.row().items() if k not in ("run_dir", "sigma_kpa")})
        row["liggghts_seconds"] = state.liggghts_seconds
        rows.append(row)
    return pd.DataFrame(rows)


def write_results(campaign, states):
    """``OUT/results.csv`` (atomically) from the finished runs; returns the table."""
    table = results_table(states)
    buffer = io.StringIO()
    table.to_csv(buffer, index=False)
    write_text_atomic(Path(campaign.output) / "results.csv", buffer.getvalue())
    return table


def estimated_cost(run):
    """Sub-sphere steps of a run's shearing stage: longest runs start first, so the last one does not run alone."""

    derived = derive(run.settings, run.shape)
    spheres = len(run.shape.radii) / len(run.shape.members)
    return run.settings.grains * spheres * derived.shear_steps


def _write_plan(campaign, runs):
    out = Path(campaign.output)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "campaign.toml", campaign.text)
    write_json_atomic(out / "plan.json", {"campaign": campaign.name, "source": str(campaign.source),
                                          "runs": [r.describe() for r in runs]})


def run_campaign(campaign, runs, *, workers=None, executor=None, profile=None, progress=True, stream=None,
                 remote=None):
    """Run every run that is not done; returns the final states. Ctrl-C stops cleanly (KeyboardInterrupt after the
    interrupted runs are marked and the results of finished ones written).

    ``executor`` "local" runs them here; "slurm" hands them to ``remote(campaign, todo, stream=...)``
    (`odec.campaigns.slurm.run_on_slurm`, which the command line passes), which waits for its tasks."""
    stream = stream or sys.stderr
    _write_plan(campaign, runs)
    states = survey(campaign, runs)
    todo = sorted((s.run for s in states if s.status not in (DONE, RUNNING)), key=estimated_cost, reverse=True)
    busy = [s.run.label for s in states if s.status == RUNNING]
    done = sum(s.status == DONE for s in states)
    print(f"campaign {campaign.name}: {len(runs)} runs, {done} done, {len(todo)} to run"
          + (f", {len(busy)} running in another process" if busy else "") + f" -> {campaign.output}",
          file=stream, flush=True)
    executor = executor or campaign.executor
    checked = {s.run.key: s for s in states if s.status == DONE}
    try:
        if todo:
            if executor == "slurm":
                if remote is None:
                    raise InputError("the slurm executor needs its submitter (odec.campaigns.slurm.run_on_slurm)")
                remote(campaign, todo, stream=stream)
            else:
                finished = _run_local(campaign, todo, workers=workers, profile=profile, progress=progress,
                                      stream=stream)
                checked.update((s.run.key, s) for s in finished if s.status == DONE)
    finally:
        # runs this process checked (done before, or just run and read) are not parsed again; the others may
        # have been finished meanwhile by another process or a SLURM task
        base = runs_dir(campaign)
        states = [checked.get(run.key) or check_run(run, base / run.key) for run in runs]
        write_results(campaign, states)
        write_workspace(campaign, runs)
    return states


def _run_local(campaign, todo, *, workers, profile, progress, stream):
    profile = profile or LiggghtsProfile()
    workers = workers or campaign.workers or os.cpu_count() or 1
    board = ProgressBoard(len(todo), stream=stream) if progress else None
    base = runs_dir(campaign)

    stop = threading.Event()

    def one(run):
        callback = board.callback(run.label) if board else None
        state = RunState(run, FAILED, "did not start")
        try:
            while not stop.is_set():
                state = execute_run(run, base / run.key, profile=profile, timeout=campaign.timeout_s,
                                    progress=callback)
                if state.status != BUSY:
                    break
                stop.wait(1.0)  # another process runs it: wait for it to finish (or die), then check again
        except OdecError as error:
            state = RunState(run, FAILED, str(error))
        finally:
            if board:
                board.finished(run.label, failed=state.status != DONE)
        return state

    results = []
    with ThreadPoolExecutor(max_workers=min(workers, len(todo))) as pool:
        futures = {pool.submit(one, run) for run in todo}
        try:
            while futures:
                finished, futures = wait(futures, timeout=1.0, return_when=FIRST_COMPLETED)
                for future in finished:
                    state = future.result()
                    results.append(state)
                    if state.status not in (DONE, BUSY):
                        print(f"  {state.run.label}: {state.status}: {state.reason}", file=stream, flush=True)
        except KeyboardInterrupt:
            stop.set()
            for future in futures:
                future.cancel()
            stopped = interrupt_all_runs()
            print(f"\ncampaign {campaign.name}: interrupted; {stopped} running run(s) stopped and marked "
                  f"interrupted, finished runs kept", file=stream, flush=True)
            raise
    return results


def execute_by_key(campaign_file, output, key):
    """Run one run of a campaign, found by its key (what a SLURM job does). Returns its status."""

    campaign = load_campaign(campaign_file, output=output)
    runs = {r.key: r for r in plan_campaign(campaign)}
    if key not in runs:
        raise InputError(f"campaign {campaign_file!r} has no run {key!r} (was it edited since submission?)")
    state = execute_run(runs[key], runs_dir(campaign) / key, timeout=campaign.timeout_s)
    if state.status not in (DONE, BUSY):
        raise LiggghtsRunError(state.reason, runs_dir(campaign) / key)
    return state.status


def stale_run_folders(campaign, runs):
    """Run folders under ``OUT/runs`` that belong to no run of the campaign as it is now (edited out, or from an
    older version of its settings or scripts), sorted."""
    base = runs_dir(campaign)
    if not base.is_dir():
        return []
    keys = {run.key for run in runs}
    return sorted(p for p in base.iterdir() if p.is_dir() and p.name not in keys)


def remove_run_folders(campaign, folders):
    """Remove stale run folders (and their signac workspace links); a folder whose run is in progress elsewhere
    (its lock is held) is kept. Returns (removed, kept busy)."""
    removed, busy = [], []
    for folder in folders:
        with run_lock(folder) as mine:
            if not mine:
                busy.append(folder)
                continue
            shutil.rmtree(folder)
            removed.append(folder)
    workspace = Path(campaign.output) / "workspace"
    if workspace.is_dir():
        for link in workspace.iterdir():
            if link.is_symlink() and not link.exists():
                link.unlink()
    return removed, busy
