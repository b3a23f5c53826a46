"""The SLURM executor: one job-array task per run, submitted and watched through submitit.

Each task runs `odec.campaigns.runner.execute_by_key` on a node: it re-reads the campaign file, finds its run
by key, and runs it under the same run lock as a local campaign, so local and SLURM runs of one campaign can mix and
resume each other. submitit needs SLURM accounting (``sacct``) to learn that a task died without a result.
"""

import functools
import shutil
import time
from pathlib import Path

from ..atomic import write_json_atomic
from ..errors import InputError
from ..shear.folder import RunFolder
from ..shear.locks import run_lock
from ..validation import positive_integer
from .runner import execute_by_key

POLL_S = 2.0


def run_on_slurm(campaign, todo, *, stream, ranks=None):
    """Submit ``todo`` as a SLURM job array (through submitit) and wait for it.

    Each task runs its test on ``ranks`` MPI processes (``mpirun -np``), by default the campaign's
    ``cpus_per_task``: one task per test, its CPUs all working on it. Failures are left in the run folders for the
    survey that follows.

    Parameters
    ----------
    campaign : Campaign
        Its ``[execution.slurm]`` table sets partition, time, memory and cpus per task.
    todo : list of PlannedRun
    stream : file
        Where progress goes.
    ranks : int, optional
        MPI processes per test; each task then asks for at least that many CPUs.

    Returns
    -------
    list
        The submitted jobs.

    Raises
    ------
    InputError
        When ``sbatch`` is not on the PATH or submitit is not installed.
    """
    try:
        import submitit
    except ImportError:
        raise InputError("the slurm executor needs submitit: pip install 'odec[slurm]'") from None
    if shutil.which("sbatch") is None:
        raise InputError("the slurm executor needs SLURM here: sbatch was not found on PATH")
    output = Path(campaign.output).resolve()
    folder = output / "slurm"
    executor = submitit.AutoExecutor(folder=folder / "%j", cluster="slurm")
    ranks = positive_integer("ranks (MPI processes per run)", ranks or campaign.slurm["cpus_per_task"])
    parameters = {"timeout_min": campaign.slurm["time_min"], "mem_gb": campaign.slurm["mem_gb"],
                  "cpus_per_task": max(campaign.slurm["cpus_per_task"], ranks), "slurm_array_parallelism": len(todo),
                  "name": f"odec-{campaign.name}"}
    if campaign.slurm["partition"]:
        parameters["slurm_partition"] = campaign.slurm["partition"]
    executor.update_parameters(**parameters)
    task = functools.partial(execute_by_key, str(campaign.source), str(output), ranks=ranks)
    jobs = executor.map_array(task, [run.key for run in todo])
    labels = {job.job_id: run.label for job, run in zip(jobs, todo)}
    write_json_atomic(folder / "jobs.json", {"jobs": [{"job_id": job.job_id, "key": run.key, "label": run.label}
                                                      for job, run in zip(jobs, todo)]})
    print(f"  submitted {len(jobs)} SLURM task(s): array {jobs[0].job_id.split('_')[0]}"
          + (f", each test on {ranks} MPI ranks" if ranks > 1 else ""), file=stream, flush=True)
    try:
        last = None
        while True:
            finished = [job for job in jobs if job.done()]
            line = f"  slurm: {len(finished)}/{len(jobs)} finished"
            if line != last:
                print(line, file=stream, flush=True)
                last = line
            if len(finished) == len(jobs):
                break
            time.sleep(POLL_S)
    except KeyboardInterrupt:
        for job in jobs:
            job.cancel(check=False)
        print(f"\ncampaign {campaign.name}: interrupted; {len(jobs)} SLURM task(s) cancelled, finished runs kept",
              file=stream, flush=True)
        raise
    keys = {job.job_id: run.key for job, run in zip(jobs, todo)}
    for job in jobs:
        try:
            job.result()
        except Exception as error:  # submitit re-raises the task's error, or reports a task SLURM killed
            message = str(error).strip().splitlines()
            state = _final_state(job)
            print(f"  {labels[job.job_id]} (SLURM {job.job_id}, {state}): {message[-1] if message else error}",
                  file=stream, flush=True)
            mark_ended_task(output / "runs" / keys[job.job_id], job.job_id, state)
    return jobs


def _final_state(job, *, wait_s=30.0):
    """The job's SLURM state once accounting has caught up: right after a task is cancelled, sacct may still say
    RUNNING for a few seconds."""
    deadline = time.monotonic() + wait_s
    state = job.state
    while state in ("RUNNING", "PENDING", "COMPLETING", "UNKNOWN") and time.monotonic() < deadline:
        time.sleep(POLL_S)
        state = job.state
    return state


def mark_ended_task(run_dir, job_id, state):
    """Record in a run's ``run.json`` that its SLURM task ended without finishing it.

    For example ``CANCELLED`` by scancel, ``TIMEOUT`` or ``NODE_FAIL``: the run is marked interrupted, so the next
    ``odec campaign run`` runs it again. A run the task did finish, or one whose lock another process holds, is
    left alone.

    Parameters
    ----------
    run_dir : path
    job_id : str
    state : str
        SLURM's state of the task.

    Returns
    -------
    bool
        Whether the run was marked.
    """
    folder = RunFolder(run_dir)
    if not (folder.path / "run.json").exists():
        return False
    with run_lock(folder.path) as mine:
        if not mine:
            return False
        if folder.status in ("complete", "failed"):
            return False
        folder.update(status="interrupted", failure=f"interrupted: SLURM task {job_id} ended {state}",
                      slurm_state=state)
    return True
