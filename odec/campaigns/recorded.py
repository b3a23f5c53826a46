"""Results a campaign's runs already have elsewhere: rows of a ``results.csv`` written by an earlier campaign folder
(a committed validation table, another machine's run), used for the runs whose folders are gone.

A row stands for a run only when its key is the run's key: the key hashes every file LIGGGHTS reads, so the row
was made from exactly the run's inputs. Such a run is not run again; reports count it like a run of the folder,
say where it came from, and draw no curve for it (a table holds no history).
"""

import math
from pathlib import Path

import pandas as pd

from ..errors import InputError, ParseError
from ..shear.folder import ShearTestResult
from ..shear.states import DONE, RUNNING, RunState
from ..validation import positive_integer
from .plan import run_label

RECORDED_COLUMNS = ("key", "label", "sigma_kpa", "tau_peak_kpa")


def read_recorded(paths, runs):
    """The rows of the ``results.csv`` files ``paths`` that stand for runs of ``runs``, by key.

    Parameters
    ----------
    paths : list of path
        ``results.csv`` files written by ``odec campaign run``.
    runs : list of PlannedRun

    Returns
    -------
    dict
        {key: (path, row as a dict)} for the rows whose key is a planned run's; other rows are ignored.

    Raises
    ------
    InputError
        When a file cannot be read, lacks the key columns, holds one key twice, or gives a planned run's key with
        another label (`labels_of_the_run`) or stress (a table from another campaign than it claims).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "results.csv"
    >>> _ = path.write_text("key,label,sigma_kpa,tau_peak_kpa\\nabc,x,100,50\\n")
    >>> read_recorded([path], [])  # no planned run has that key
    {}
    """
    planned = {run.key: run for run in runs}
    found = {}
    for path in map(Path, paths):
        try:
            table = pd.read_csv(path, dtype={"key": str})
        except (OSError, ValueError) as error:
            raise InputError(f"recorded results {str(path)!r} cannot be read: {error}") from None
        missing = [c for c in RECORDED_COLUMNS if c not in table.columns]
        if missing:
            raise InputError(f"recorded results {str(path)!r} lack the column(s) {', '.join(missing)}: "
                             f"not a results.csv of odec campaign run")
        for row in table.to_dict("records"):
            run = planned.get(row["key"])
            if run is None:
                continue
            if row["key"] in found:
                raise InputError(f"recorded results: run {row['key']} ({run.label}) appears twice "
                                 f"({found[row['key']][0]} and {path})")
            sigma = float(row["sigma_kpa"])
            if row["label"] not in labels_of_the_run(run) or not math.isclose(sigma, run.sigma_kpa):
                raise InputError(f"recorded results {str(path)!r}: the row of key {row['key']} is "
                                 f"{row['label']!r} at {sigma:g} kPa, but the campaign's run of that key is "
                                 f"{run.label!r} at {run.sigma_kpa:g} kPa")
            found[row["key"]] = (path, row)
    return found


def labels_of_the_run(run):
    """The labels a recorded row of ``run``'s key may carry: its own, and the one the same test has in a campaign
    without a grains axis (no ``-{grains}g`` token), as a sample-size study's row taken from the table of a campaign
    that ran that size alone (table 7.1's 416 grains in the 2D size study).

    Parameters
    ----------
    run : PlannedRun

    Returns
    -------
    set of str

    Examples
    --------
    >>> from types import SimpleNamespace as Run
    >>> run = Run(label="daytona-2d-416g-50kPa-a1", material="daytona", dimension=2, sigma_kpa=50.0, assembly=1)
    >>> sorted(labels_of_the_run(run))
    ['daytona-2d-416g-50kPa-a1', 'daytona-2d-50kPa-a1']
    """
    return {run.label, run_label(run.material, run.dimension, run.sigma_kpa, run.assembly)}


def recorded_state(run, path, row):
    """A done `RunState` for ``run`` from its recorded row.

    Parameters
    ----------
    run : PlannedRun
    path : path
        The table the row came from (kept in the state's reason).
    row : dict

    Returns
    -------
    RunState

    Raises
    ------
    InputError
        When the row's numbers are missing or not finite.
    """
    origin = row.get("recorded_from")  # a row that was itself recorded keeps where it was first
    origin = origin if isinstance(origin, str) and origin else str(path)
    try:
        result = ShearTestResult.from_row(row, origin)
    except ParseError as error:
        raise InputError(f"recorded results {str(path)!r}, run {run.label}: {error}") from None
    seconds = _optional_number(row, "liggghts_seconds", run, path)
    ranks = _optional_number(row, "mpi_ranks", run, path)  # tables written before odec recorded ranks ran serially
    ranks = 1 if ranks is None else positive_integer(f"recorded results {str(path)!r}, run {run.label}: mpi_ranks",
                                                     ranks)
    return RunState(run, DONE, f"recorded in {origin}", result, seconds, ranks)


def _optional_number(row, column, run, path):
    """A recorded row's optional number: a float, or None when the column is missing or empty (NaN)."""
    value = row.get(column)
    try:
        value = None if value is None else float(value)
    except (TypeError, ValueError):
        raise InputError(f"recorded results {str(path)!r}, run {run.label}: {column} {value!r} is not a number") from None
    return value if value is not None and math.isfinite(value) else None


def with_recorded(states, recorded):
    """``states`` with each run that is not done in its folder but has a recorded row taken as done from the row.

    A run done in its folder keeps its own result; one running in another process stays running.

    Parameters
    ----------
    states : list of RunState
    recorded : dict
        From `read_recorded`.

    Returns
    -------
    list of RunState
        In the order given.
    """
    out = []
    for state in states:
        entry = recorded.get(state.run.key)
        if entry is not None and state.status not in (DONE, RUNNING):
            state = recorded_state(state.run, *entry)
        out.append(state)
    return out


def is_recorded(state):
    """Whether a done state comes from a recorded row rather than from its run folder.

    Parameters
    ----------
    state : RunState

    Returns
    -------
    bool
    """
    return state.status == DONE and state.result is not None and state.result.recorded_from is not None
