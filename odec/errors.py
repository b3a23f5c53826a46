"""The package's own errors: every failure a user can cause is one of these."""


class OdecError(Exception):
    """Base class of every error odec raises on purpose."""


class InputError(OdecError, ValueError):
    """An input value or file was refused; the message names it."""


class LiggghtsNotFoundError(OdecError, FileNotFoundError):
    """The LIGGGHTS binary could not be found."""


class LiggghtsRunError(OdecError, RuntimeError):
    """A LIGGGHTS run failed, was interrupted or lost particles.

    Attributes
    ----------
    run_dir : pathlib.Path
        The run directory, kept for inspection.
    reason : str
        The ERROR line, "interrupted", "timed out" or "N particles lost".
    seconds, last_step : float, int or None
        How long the binary ran and the last step it reported, when it ran at all.
    """

    def __init__(self, reason, run_dir, *, seconds=None, last_step=None):
        self.reason = reason
        self.run_dir = run_dir
        self.seconds = seconds
        self.last_step = last_step
        super().__init__(f"LIGGGHTS run failed: {reason} (run directory: {run_dir})")


class ParseError(OdecError, ValueError):
    """A LIGGGHTS output file is malformed or incomplete; the message names it."""
