"""The states a shear test (a campaign's run) can be in, and the record of one test's state (no heavy imports:
the command line reads these before it loads the science)."""

from dataclasses import dataclass

DONE, FAILED, INTERRUPTED, RUNNING, PENDING, BUSY = "done", "failed", "interrupted", "running", "pending", "busy"


@dataclass
class RunState:
    """One run's state: ``status`` done / failed / interrupted / running (its lock held elsewhere) / pending / busy,
    why, and its `ShearTestResult`, LIGGGHTS seconds and MPI ranks when done."""

    run: object  # PlannedRun
    status: str
    reason: str = ""
    result: object = None
    liggghts_seconds: float | None = None
    mpi_ranks: int = 1
