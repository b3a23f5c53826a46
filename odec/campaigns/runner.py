"""Running a campaign: each run in ``OUT/runs/<key>/``, locally in parallel or on SLURM, resumable.

Local runs go through the executor every shear test uses (`odec.shear.executor`: done only when its outputs check
out, locked while it runs, resumed where it stopped); a SLURM task runs its one run through the same
`execute_run`. This module adds what a campaign has beyond its runs: its plan, results table and workspace.
"""

import io
import shutil
import sys
from pathlib import Path

from ..atomic import write_json_atomic, write_text_atomic
from ..errors import InputError, LiggghtsRunError
from ..liggghts.profile import LiggghtsProfile, ProgressBoard
from ..shear import executor as tests_executor
from ..shear.executor import check_run  # noqa: F401 (importable here)
from ..shear.locks import run_lock
from ..shear.states import BUSY, DONE, FAILED, INTERRUPTED, PENDING, RUNNING, RunState  # noqa: F401 (importable here)
from .plan import plan_campaign
from .recorded import is_recorded, with_recorded
from .spec import load_campaign
from .workspace import write_workspace


def runs_dir(campaign):
    """The folder of a campaign's run folders: ``OUT/runs``.

    Parameters
    ----------
    campaign : Campaign

    Returns
    -------
    path
    """
    return Path(campaign.output) / "runs"


def survey(campaign, runs):
    r"""The state of every run of a campaign, from its folder (`odec.shear.executor.survey`).

    Parameters
    ----------
    campaign : Campaign
    runs : list of PlannedRun

    Returns
    -------
    list of RunState
        In the order given.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.campaigns.plan import plan_campaign
    >>> from odec.campaigns.spec import load_campaign
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tiny.toml"
    >>> _ = path.write_text('[campaign]\nname = "tiny"\n[[material]]\nname = "rounded"\nparticles = "spheres"\n'
    ...                     '[grid]\nnormal_stress_kpa = [100, 200]\ndimensions = [3]\n')
    >>> campaign = load_campaign(path, output=path.parent / "out")
    >>> [state.status for state in survey(campaign, plan_campaign(campaign))]  # 2 stresses x 3 assemblies
    ['pending', 'pending', 'pending', 'pending', 'pending', 'pending']
    """
    return tests_executor.survey(runs, runs_dir(campaign))


def execute_run(run, run_dir, *, profile=None, timeout=None, progress=None):
    """Run one planned run unless it is done or running elsewhere (`odec.shear.executor.execute_run`).

    Parameters
    ----------
    run : PlannedRun
    run_dir : path
    profile : LiggghtsProfile, optional
    timeout : float, optional
        Seconds.
    progress : callable, optional

    Returns
    -------
    RunState
    """
    return tests_executor.execute_run(run, run_dir, profile=profile, timeout=timeout, progress=progress)


RESULT_COLUMNS = ("label", "material", "dimension", "sigma_kpa", "assembly", "seed", "key", "shape")


def results_table(states):
    """One row per finished run (planned fields, then the shear test's results), in plan order.

    Parameters
    ----------
    states : list of RunState

    Returns
    -------
    DataFrame
        The columns of ``results.csv`` (docs/campaigns.md); empty when no run is done.
    """
    import pandas as pd

    rows = []
    for state in states:
        if state.status != DONE:
            continue
        row = {k: v for k, v in state.run.describe().items() if k in RESULT_COLUMNS}
        row.update({k: v for k, v in state.result.row().items() if k not in ("run_dir", "sigma_kpa")})
        row["liggghts_seconds"] = state.liggghts_seconds
        row["mpi_ranks"] = state.mpi_ranks  # LIGGGHTS processes the run took (odec campaign run --ranks)
        # a run taken from an earlier results table (odec.campaigns.recorded) says which
        row["recorded_from"] = state.result.recorded_from or ""
        rows.append(row)
    return pd.DataFrame(rows)


def write_results(campaign, states):
    """Write ``OUT/results.csv`` (atomically) from the finished runs.

    Parameters
    ----------
    campaign : Campaign
    states : list of RunState

    Returns
    -------
    DataFrame
        The table written.
    """
    table = results_table(states)
    buffer = io.StringIO()
    table.to_csv(buffer, index=False)
    write_text_atomic(Path(campaign.output) / "results.csv", buffer.getvalue())
    return table


def _write_plan(campaign, runs):
    out = Path(campaign.output)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "campaign.toml", campaign.text)
    write_json_atomic(out / "plan.json", {"campaign": campaign.name, "source": str(campaign.source),
                                          "runs": [r.describe() for r in runs]})


def run_campaign(campaign, runs, *, workers=None, executor=None, profile=None, progress=True, stream=None,
                 remote=None, recorded=None, order="cost"):
    """Run every run that is not done, locally or on SLURM.

    Ctrl-C stops cleanly: the interrupted runs are marked and the results of finished ones written, then
    KeyboardInterrupt is raised again.

    Parameters
    ----------
    campaign : Campaign
    runs : list of PlannedRun
    workers : int, optional
        LIGGGHTS processes at once (local); the campaign's own by default.
    executor : {"local", "slurm"}, optional
        The campaign's own by default.
    profile : LiggghtsProfile, optional
    progress : bool, optional
        Print progress lines.
    stream : file, optional
        Where progress and failures go.
    remote : callable, optional
        For "slurm": ``remote(campaign, todo, stream=...)`` submits and waits
        (`odec.campaigns.slurm.run_on_slurm`, which the command line passes).
    recorded : dict, optional
        Recorded results of runs whose folders are gone (`odec.campaigns.recorded.read_recorded`): those runs are
        not run again and enter the results table from their rows.
    order : {"cost", "assembly"}, optional
        The order in which runs start (`odec.shear.executor.start_order`): the costliest first, or assembly by
        assembly.

    Returns
    -------
    list of RunState
        The final state of every run.

    Raises
    ------
    InputError
        For "slurm" without ``remote``.
    """
    stream = stream or sys.stderr
    _write_plan(campaign, runs)
    states = with_recorded(survey(campaign, runs), recorded or {})
    todo = tests_executor.start_order([s.run for s in states if s.status not in (DONE, RUNNING)], order)
    busy = [s.run.label for s in states if s.status == RUNNING]
    done = sum(s.status == DONE for s in states)
    taken = sum(is_recorded(s) for s in states)
    print(f"campaign {campaign.name}: {len(runs)} runs, {done} done"
          + (f" ({taken} from recorded results)" if taken else "") + f", {len(todo)} to run"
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
                board = ProgressBoard(len(todo), stream=stream) if progress else None
                finished = tests_executor.execute_all(todo, runs_dir(campaign), workers=workers or campaign.workers,
                                                profile=profile, timeout=campaign.timeout_s, board=board,
                                                stream=stream, name=f"campaign {campaign.name}",
                                                keep_order=True)
                checked.update((s.run.key, s) for s in finished if s.status == DONE)
    finally:
        # runs this process checked (done before, or just run and read) are not parsed again; the others may
        # have been finished meanwhile by another process or a SLURM task
        base = runs_dir(campaign)
        # (recorded runs are among the checked ones: with_recorded above made them done)
        states = [checked.get(run.key) or tests_executor.check_run(run, base / run.key) for run in runs]
        write_results(campaign, states)
        write_workspace(campaign, runs)
    return states


def execute_by_key(campaign_file, output, key, ranks=1):
    """Run one run of a campaign, found by its key (what a SLURM task does).

    Parameters
    ----------
    campaign_file : str or path
    output : str or path
        The campaign's output folder.
    key : str
    ranks : int, optional
        MPI processes for the run (``mpirun -np``; 1 runs LIGGGHTS alone).

    Returns
    -------
    str
        The run's status.

    Raises
    ------
    InputError
        When the campaign has no run of that key (edited since submission).
    LiggghtsRunError
        When the run fails.
    """

    campaign = load_campaign(campaign_file, output=output)
    runs = {r.key: r for r in plan_campaign(campaign)}
    if key not in runs:
        raise InputError(f"campaign {campaign_file!r} has no run {key!r} (was it edited since submission?)")
    profile = LiggghtsProfile(ranks=ranks) if ranks > 1 else None
    state = execute_run(runs[key], runs_dir(campaign) / key, profile=profile, timeout=campaign.timeout_s)
    if state.status not in (DONE, BUSY):
        raise LiggghtsRunError(state.reason, runs_dir(campaign) / key)
    return state.status


def stale_run_folders(campaign, runs):
    """Run folders under ``OUT/runs`` that belong to no run of the campaign as it is now.

    They were edited out, or come from an older version of its settings or scripts.

    Parameters
    ----------
    campaign : Campaign
    runs : list of PlannedRun

    Returns
    -------
    list of path
        Sorted.
    """
    base = runs_dir(campaign)
    if not base.is_dir():
        return []
    keys = {run.key for run in runs}
    return sorted(p for p in base.iterdir() if p.is_dir() and p.name not in keys)


def remove_run_folders(campaign, folders):
    """Remove stale run folders and their signac workspace links; a folder whose lock is held elsewhere is kept.

    Parameters
    ----------
    campaign : Campaign
    folders : list of path
        From `stale_run_folders`.

    Returns
    -------
    removed : list of path
    busy : list of path
        Kept: in progress in another process.
    """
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
