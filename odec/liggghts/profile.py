"""The one module that knows how to find, launch and judge the LIGGGHTS binary.

A run succeeds only when the binary exited 0, the script's sentinel line was printed and no particle was lost.
LIGGGHTS exits 0 when it is interrupted (it writes ``restart_forced_liggghts_<step>.data``), so the exit status alone
proves nothing. The profile only runs and judges: what a run's folder records about it (``run.json``) is written
by its folder (`odec.shear.folder.RunFolder`), from the outcome or the error the profile returns.
"""

import contextlib
import inspect
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, LiggghtsNotFoundError, LiggghtsRunError
from ..validation import positive_integer
from .markers import CONSOLIDATING, SENTINEL, STAGE, THERMO_ROW, fields_of, parse_screen  # noqa: F401 (SENTINEL)

INSTALL_HINT = (
    "install it with 'apt-get install -y liggghts' (Debian/Ubuntu), "
    "or point the ODEC_LIGGGHTS environment variable at the binary"
)


@dataclass
class RunProgress:
    """Where a running script is: its stage (``insert``, ``settle``, ``approach``, ``consolidate``, ``shear``),
    the last step, and for consolidation its criteria (relative platen-force error and kinetic-energy ratio
    against their tolerances), for shearing the fraction done."""

    step: int = 0
    stage: str = "start"
    force_error: float | None = None
    force_tolerance: float | None = None
    ke_ratio: float | None = None
    ke_tolerance: float | None = None
    shear_from: int | None = None
    shear_steps: int | None = None

    def update(self, line):
        """Take one screen line.

        Parameters
        ----------
        line : str

        Returns
        -------
        bool
            True when it changed what is shown.
        """
        match = THERMO_ROW.match(line)
        if match:
            self.step = int(match.group(1))
            return True
        match = STAGE.match(line)
        if match:
            self.stage = match.group(1)
            fields = fields_of(match.group(2))
            if self.stage == "shear" and "steps" in fields:
                self.shear_steps, self.shear_from = int(fields["steps"]), int(fields.get("from", self.step))
            return True
        match = CONSOLIDATING.match(line)
        if match:
            try:
                self.force_error, self.force_tolerance, self.ke_ratio, self.ke_tolerance = (
                    abs(float(v)) for v in match.groups())
            except ValueError:
                return False
            return True
        return False

    @property
    def shear_fraction(self):
        if self.stage != "shear" or not self.shear_steps:
            return None
        return min(1.0, max(0.0, (self.step - self.shear_from) / self.shear_steps))

    def describe(self):
        """A short text for a progress line: the stage and step, the consolidation criteria, or the shear's progress.

        Returns
        -------
        str
        """
        if self.stage == "consolidate" and self.force_error is not None:
            return (f"consolidating: force error {100 * self.force_error:.1f}% (target "
                    f"{100 * self.force_tolerance:g}%), KE ratio {self.ke_ratio:.1e} (target {self.ke_tolerance:.0e})")
        if self.shear_fraction is not None:
            return f"shearing {100 * self.shear_fraction:.0f}%"
        return f"{self.stage} (step {self.step})"


@dataclass
class RunOutcome:
    """What a finished, successful run left: its directory, elapsed seconds, the sentinel line's fields, the
    last step, the binary that ran it and its number of MPI ranks."""

    run_dir: Path
    seconds: float
    sentinel_fields: dict
    steps: int
    liggghts_version: str = ""
    liggghts_binary: str = ""
    ranks: int = 1


class LiggghtsProfile:
    """How to run LIGGGHTS here: which binary and how to launch it, serially or as ``ranks`` MPI processes.

    Parameters
    ----------
    binary : str or path, optional
        The binary; default ``$ODEC_LIGGGHTS``, else ``liggghts`` on PATH.
    ranks : int, optional
        MPI processes per run (``mpirun -np ranks``; 1, the default, runs the binary alone). The domain is split
        along one axis (`processor_grid`). A run's trajectory depends on how the domain is split, so the same
        test run with another number of ranks is another realisation of it (docs/performance.md).

    Raises
    ------
    LiggghtsNotFoundError
        When the binary, or ``mpirun`` for more than one rank, is missing.
    InputError
        When ``ranks`` is not a whole number from 1 to the machine's cores.
    """

    def __init__(self, binary=None, *, ranks=1):
        self.binary = self._find(binary)
        self.ranks = check_ranks(ranks)
        self.mpirun = None
        if self.ranks > 1:
            self.mpirun = shutil.which("mpirun")
            if self.mpirun is None:
                raise LiggghtsNotFoundError(f"{self.ranks} ranks need mpirun, which is not on PATH (Debian's "
                                            f"liggghts package brings it: apt-get install -y liggghts)")
        self._version = None

    @staticmethod
    def _find(binary):
        candidate = binary or os.environ.get("ODEC_LIGGGHTS") or "liggghts"
        found = shutil.which(str(candidate))
        if found is None:
            origin = "ODEC_LIGGGHTS" if (binary is None and os.environ.get("ODEC_LIGGGHTS")) else "binary"
            raise LiggghtsNotFoundError(f"LIGGGHTS {origin} {str(candidate)!r} not found: {INSTALL_HINT}")
        return found

    def version(self):
        """The binary's first output line, e.g. ``LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, ...)`` (asked once).

        Returns
        -------
        str

        Raises
        ------
        LiggghtsNotFoundError
            When the binary is missing or does not start as LIGGGHTS.
        """
        if self._version is None:
            # LIGGGHTS prints its version and then reads the (empty) input.
            with private_session_dir(liggghts_environment()) as env:
                proc = subprocess.run(
                    [self.binary, "-log", "none"], input="", capture_output=True, text=True, errors="replace",
                    timeout=60, env=env,
                )
            lines = [l for l in proc.stdout.splitlines() if l.startswith("LIGGGHTS")]
            if not lines:
                said = (proc.stdout + proc.stderr).strip().splitlines()
                raise LiggghtsNotFoundError(f"{self.binary} did not start as LIGGGHTS (exit status {proc.returncode}): "
                                            + (" / ".join(said[:3]) if said else "no output"))
            self._version = lines[0].strip()
        return self._version

    def run(self, run_dir, script="in.liggghts", *, total_steps=None, timeout=None, progress=None, split_axis="y"):
        """Run ``script`` inside ``run_dir`` and judge the outcome (`judge_run`).

        Writes ``log.liggghts`` (LIGGGHTS' log) and ``screen.txt`` (everything the binary printed), nothing else;
        with more than one rank also ``<script>.ranksN``, the script with its ``processors 1 1 1`` line set for
        N ranks (`write_parallel_script`).

        Parameters
        ----------
        run_dir : path
        script : str, optional
            The input script's name in ``run_dir``.
        total_steps : int, optional
            For progress.
        timeout : float, optional
            Seconds before the run is stopped.
        progress : callable, optional
            ``progress(steps_done, total_steps, state)``, called as thermo rows and stage lines arrive, with ``state``
            a `RunProgress`.
        split_axis : {"x", "y", "z"}, optional
            The axis the domain is split along when there is more than one rank.

        Returns
        -------
        RunOutcome
            Its seconds, the sentinel's fields, its last step, the binary and its version.

        Raises
        ------
        LiggghtsRunError
            On any failure, with the seconds it ran and its last step.
        """
        run_dir = Path(run_dir)
        version = self.version()
        env = liggghts_environment()
        if self.ranks > 1:
            script = write_parallel_script(run_dir, script, self.ranks, split_axis)
            env.update(mpirun_environment())
        started = time.monotonic()
        screen_path = run_dir / "screen.txt"
        last_step = 0
        killed_by = None
        with open(screen_path, "w", buffering=1) as screen, private_session_dir(env) as env:
            # stdbuf makes the binary's stdout line-buffered so progress and late errors are captured.
            command = [self.binary, "-in", script, "-log", "log.liggghts", "-echo", "none"]
            if self.ranks > 1:
                command = [self.mpirun, "-np", str(self.ranks), "--bind-to", "none"] + command
            if shutil.which("stdbuf"):
                command = ["stdbuf", "-oL", "-eL"] + command
            if shutil.which("setpriv"):
                # LIGGGHTS dies with the thread that started it, so a killed odec leaves no orphan run behind
                # (it runs in its own session, so Ctrl-C and kill -9 of odec would not reach it otherwise)
                command = ["setpriv", "--pdeathsig", "KILL", "--"] + command
            proc = subprocess.Popen(
                command, cwd=run_dir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL, text=True, encoding="utf-8", errors="replace", bufsize=1, env=env,
                start_new_session=True,
            )
            with _RUNNING_LOCK:
                _RUNNING[proc.pid] = proc
            timer = None
            if timeout:
                def _expire():
                    nonlocal killed_by
                    killed_by = "timed out"
                    _terminate(proc)
                timer = threading.Timer(timeout, _expire)
                timer.start()
            state = RunProgress()
            with_state = progress is not None and _accepts_state(progress)
            try:
                for line in proc.stdout:
                    screen.write(line)
                    if state.update(line):
                        last_step = state.step
                        if with_state:
                            progress(last_step, total_steps, state)
                        elif progress is not None and THERMO_ROW.match(line):
                            progress(last_step, total_steps)
                proc.wait()
            except KeyboardInterrupt:
                killed_by = "interrupted"
                _terminate(proc)
                raise_after = True
            else:
                raise_after = False
            finally:
                if timer is not None:
                    timer.cancel()
                with _RUNNING_LOCK:
                    _RUNNING.pop(proc.pid, None)
                    if proc.pid in _INTERRUPTED:
                        _INTERRUPTED.discard(proc.pid)
                        killed_by = killed_by or "interrupted"
        seconds = time.monotonic() - started
        try:
            outcome = judge_run(run_dir, returncode=proc.returncode, killed_by=killed_by)
        except LiggghtsRunError as error:
            error.seconds, error.last_step = seconds, last_step
            if raise_after:
                interrupt = KeyboardInterrupt()
                interrupt.run_error = error  # the folder still records the run as interrupted
                raise interrupt from error
            raise
        return RunOutcome(run_dir=run_dir, seconds=seconds, sentinel_fields=outcome, steps=last_step,
                          liggghts_version=version, liggghts_binary=self.binary, ranks=self.ranks)


SERIAL_PROCESSORS = re.compile(r"^processors\s+1\s+1\s+1\s*(#.*)?$", re.MULTILINE)


def check_ranks(ranks, *, cores=None):
    """``ranks`` as an int, checked: a whole number from 1 to the machine's cores.

    Parameters
    ----------
    ranks : int
        A whole number (`odec.validation.positive_integer`).
    cores : int, optional
        Default ``os.cpu_count()``.

    Returns
    -------
    int

    Raises
    ------
    InputError

    Examples
    --------
    >>> check_ranks(2, cores=2)
    2
    >>> check_ranks(3, cores=2)
    Traceback (most recent call last):
    ...
    odec.errors.InputError: ranks: 3 MPI processes per run, but this machine has 2 cores
    """
    cores = cores or os.cpu_count() or 1
    ranks = positive_integer("ranks (MPI processes per run)", ranks)
    if ranks > cores:
        raise InputError(f"ranks: {ranks} MPI processes per run, but this machine has {cores} cores")
    return ranks


def processor_grid(ranks, split_axis="y"):
    """LIGGGHTS' ``processors`` grid that splits the domain into ``ranks`` slabs along one axis.

    A shear box is best split across the shear (``y`` in 3D): every slab then holds the same share of grains
    throughout the test. A quasi-2D layer, whose grains all sit in the plane y = 0, is split along ``x``.

    Parameters
    ----------
    ranks : int
    split_axis : {"x", "y", "z"}

    Returns
    -------
    str

    Examples
    --------
    >>> processor_grid(2), processor_grid(2, "x")
    ('1 2 1', '2 1 1')
    """
    if split_axis not in ("x", "y", "z"):
        raise InputError(f"split_axis must be 'x', 'y' or 'z', got {split_axis!r}")
    return " ".join(str(ranks) if axis == split_axis else "1" for axis in "xyz")


def parallel_script(text, grid, *, name="script"):
    r"""A serial script's text with its one ``processors 1 1 1`` line replaced by ``processors <grid>``.

    The serial line is what a run's key hashes (`odec.shear.setup.run_key`), so the number of ranks, a choice of
    how to run the test, leaves the key unchanged.

    Parameters
    ----------
    text : str
    grid : str
        E.g. ``"1 2 1"`` (`processor_grid`).
    name : str, optional
        The script's name, for the error.

    Returns
    -------
    str

    Raises
    ------
    InputError
        When the script has no such line, or more than one.

    Examples
    --------
    >>> parallel_script("units si\nprocessors      1 1 1\nrun 0\n", "1 2 1")
    'units si\nprocessors      1 2 1\nrun 0\n'
    """
    found = SERIAL_PROCESSORS.findall(text)
    if len(found) != 1:
        raise InputError(f"{name}: running on several MPI ranks needs exactly one 'processors 1 1 1' line to set "
                         f"the domain's split, found {len(found)}")
    return SERIAL_PROCESSORS.sub(lambda m: re.sub(r"1\s+1\s+1", grid, m.group(0), count=1), text)


def write_parallel_script(run_dir, script, ranks, split_axis="y"):
    """Write ``<script>.ranksN`` beside ``script``: the script split into ``ranks`` slabs along ``split_axis``
    (`processor_grid`, `parallel_script`).

    Parameters
    ----------
    run_dir : path
    script : str
        The serial script's name in ``run_dir``.
    ranks : int
    split_axis : {"x", "y", "z"}, optional

    Returns
    -------
    str
        The new script's name.
    """
    run_dir = Path(run_dir)
    name = f"{script}.ranks{ranks}"
    text = parallel_script((run_dir / script).read_text(), processor_grid(ranks, split_axis),
                           name=str(run_dir / script))
    (run_dir / name).write_text(text)
    return name


def mpirun_environment():
    """What Open MPI's ``mpirun`` needs here: permission to run as root (containers, CI) and no single-copy
    shared-memory mechanism (it needs ptrace, which containers forbid).

    Returns
    -------
    dict of str to str
    """
    env = {"OMPI_MCA_btl_vader_single_copy_mechanism": "none"}
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


@contextlib.contextmanager
def private_session_dir(env):
    """``env`` with a temporary folder of its own for Open MPI's session directory, removed afterwards.

    Every LIGGGHTS process, even a serial one, starts Open MPI, which creates ``ompi.<host>.<uid>`` in the
    temporary directory. Two processes started at the same moment race to create it and the loser aborts in
    ``MPI_Init`` ("A call to mkdir was unable to create the desired directory ... File exists"; measured: the first
    test of a two-worker campaign, open-mpi/ompi#8510). A folder per process has nothing to race for.

    Parameters
    ----------
    env : dict of str to str
        The environment to run in.

    Yields
    ------
    dict of str to str
        A copy of ``env`` whose ``TMPDIR`` and ``OMPI_MCA_orte_tmpdir_base`` name the folder.
    """
    base = tempfile.mkdtemp(prefix="odec-ompi-")
    try:
        yield {**env, "TMPDIR": base, "OMPI_MCA_orte_tmpdir_base": base}
    finally:
        shutil.rmtree(base, ignore_errors=True)


def _accepts_state(callback):
    """Whether ``callback`` takes a third argument (the `RunProgress`); plain ``(step, total)`` callbacks
    are still served."""
    try:
        parameters = inspect.signature(callback).parameters.values()
    except (TypeError, ValueError):
        return False
    positional = [p for p in parameters if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    return len(positional) >= 3 or any(p.kind == p.VAR_POSITIONAL for p in parameters)


def liggghts_environment():
    """The environment LIGGGHTS runs in: ours, without the variables of a SLURM job step or an MPI launcher.

    Debian's LIGGGHTS is linked with Open MPI, which, seeing a SLURM step, believes srun launched it directly and
    aborts (it was not built with SLURM's PMI). odec runs it as a serial singleton, so those variables are dropped.

    Returns
    -------
    dict of str to str

    Examples
    --------
    >>> import os
    >>> os.environ["SLURM_STEP_ID"] = "0"
    >>> "SLURM_STEP_ID" in liggghts_environment()
    False
    >>> del os.environ["SLURM_STEP_ID"]
    """
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "PMI_", "PMIX_", "OMPI_"))}
    env.update(OMPI_MCA_plm_rsh_agent="", PYTHONUNBUFFERED="1")
    return env


_RUNNING = {}  # pid -> Popen of every LIGGGHTS process this Python process is running
_INTERRUPTED = set()
_RUNNING_LOCK = threading.Lock()


def interrupt_all_runs():
    """Stop every LIGGGHTS run in progress in this process (e.g. on Ctrl-C); each of them then fails as "interrupted".

    Returns
    -------
    int
        How many runs were stopped.
    """
    with _RUNNING_LOCK:
        procs = list(_RUNNING.values())
        _INTERRUPTED.update(p.pid for p in procs)
    for proc in procs:
        _terminate(proc)
    return len(procs)


def _terminate(proc):
    """Stop LIGGGHTS and whatever it started (SIGTERM, then SIGKILL)."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=10)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def judge_run(run_dir, *, returncode, killed_by=None, screen=None):
    """Decide from what a run left whether it succeeded.

    Parameters
    ----------
    run_dir : path
        The run's folder (``screen.txt`` and LIGGGHTS' restart files).
    returncode : int
        LIGGGHTS' exit status.
    killed_by : str, optional
        Why odec stopped the run ("timed out", "interrupted"), when it did.
    screen : ScreenRecord, optional
        The run's ``screen.txt`` already parsed (`odec.liggghts.markers.parse_screen`); read here otherwise.

    Returns
    -------
    dict of str to str
        The sentinel's ``key=value`` fields (inserted, atoms, lost, ...).

    Raises
    ------
    LiggghtsRunError
        Quoting the first ``ERROR:`` line, or saying "interrupted", "timed out", "exit status N", "no sentinel" or
        "N particles lost".
    """
    run_dir = Path(run_dir)
    if screen is None:
        path = run_dir / "screen.txt"
        screen = parse_screen(path.read_text(errors="replace") if path.exists() else "")
    log_path = run_dir / "log.liggghts"
    log = log_path.read_text(errors="replace") if log_path.exists() else ""
    errors = screen.errors or parse_screen(log).errors
    if errors:
        raise LiggghtsRunError(errors[0], run_dir)
    if killed_by:
        raise LiggghtsRunError(killed_by, run_dir)
    if list(run_dir.glob("restart_forced_liggghts_*")):
        raise LiggghtsRunError("interrupted (LIGGGHTS wrote a forced restart file)", run_dir)
    if returncode != 0:
        if returncode < 0:
            raise LiggghtsRunError(f"interrupted (killed by signal {-returncode})", run_dir)
        raise LiggghtsRunError(f"exit status {returncode}", run_dir)
    if screen.sentinel is None:
        raise LiggghtsRunError("interrupted: the script's final sentinel line was never printed", run_dir)
    lost = int(float(screen.sentinel.get("lost", 0)))
    if lost != 0:
        raise LiggghtsRunError(f"{lost} particles lost", run_dir)
    return screen.sentinel


class ProgressBoard:
    """Progress of several concurrent runs on one status line (stderr): each run's stage, with the consolidation
    criteria against their targets and the shear's percentage and estimated time left.

    On a terminal the line is rewritten at most once a second; otherwise (logs, CI) a plain line is printed at
    most every ``interval`` seconds, so long jobs show signs of life without flooding the log.
    """

    def __init__(self, total_runs, *, stream=None, interval=30.0):
        self.total_runs = total_runs
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.interval = 1.0 if self.tty else interval
        self.state = {}
        self.shear_started = {}
        self.done = 0
        self.failed = 0
        self._last = 0.0
        self._lock = threading.Lock()

    def callback(self, label):
        """A progress callback for the run called ``label``.

        Parameters
        ----------
        label : str

        Returns
        -------
        callable
            ``progress(step, total, state)``.
        """
        def report(step, total, state=None):
            with self._lock:
                self.state[label] = (step, total, state)
                if state is not None and state.shear_fraction is not None and label not in self.shear_started:
                    self.shear_started[label] = (time.monotonic(), state.shear_fraction)
                self._show()
        return report

    def finished(self, label, *, failed=False):
        """Take the run called ``label`` off the board and count it as finished (or failed).

        Parameters
        ----------
        label : str
        failed : bool, optional

        Returns
        -------
        None
        """
        with self._lock:
            self.state.pop(label, None)
            self.shear_started.pop(label, None)
            self.done += 1
            self.failed += bool(failed)
            self._show(force=True)

    def _describe(self, label, step, total, state):
        if state is None:
            return f"{label} {min(99.0, 100.0 * step / total):.0f}%" if total else f"{label} step {step}"
        text = f"{label} {state.describe()}"
        fraction = state.shear_fraction
        if fraction is not None and label in self.shear_started:
            started, first = self.shear_started[label]
            if fraction > first + 0.01:
                left = (time.monotonic() - started) * (1.0 - fraction) / (fraction - first)
                text += f", about {_duration(left)} left"
        return text

    def _show(self, force=False):
        now = time.monotonic()
        if not force and now - self._last < self.interval:
            return
        self._last = now
        running = "; ".join(self._describe(label, *value) for label, value in sorted(self.state.items()))
        failed = f", {self.failed} failed" if self.failed else ""
        line = (f"runs finished {self.done}/{self.total_runs}{failed}, {len(self.state)} running"
                + (f": {running}" if running else ""))
        if self.tty:
            self.stream.write("\r\x1b[2K" + line[:max(80, shutil.get_terminal_size().columns - 1)])
            if self.done == self.total_runs:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _duration(seconds):
    seconds = max(0, int(round(seconds)))
    return f"{seconds // 60} min {seconds % 60:02d} s" if seconds >= 60 else f"{seconds} s"
