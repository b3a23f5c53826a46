"""What every odec plot shares: user text (sample, grain, file and material names) is drawn exactly as typed.

Matplotlib parses text between two ``$`` as mathtext, so a sample called ``$$`` crashed a plot and ``a_$x$`` lost
its dollars. Every plotting function runs under `plain_text`, which switches that parsing off; axes that would
need mathtext for their own tick labels (log scales) get plain number labels from `plain_log_ticks`.
"""

import functools
import threading

# matplotlib's pyplot and rcParams are process-wide and not thread-safe (campaign runs draw their pictures from
# worker threads): one plotting function runs at a time, so rc_context's save-and-restore never interleaves
_PLOTTING = threading.RLock()


def plain_text(function):
    r"""Decorate a plotting function so that no text it draws is parsed as mathtext (``$`` and ``\`` stay).

    Plotting functions run one at a time in a process (matplotlib is not thread-safe).

    Parameters
    ----------
    function : callable

    Returns
    -------
    callable

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> @plain_text
    ... def title_of(text):
    ...     fig, ax = plt.subplots()
    ...     shown = ax.set_title(text).get_text()
    ...     plt.close(fig)
    ...     return shown
    >>> title_of("sample $1")
    'sample $1'
    """
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        import matplotlib

        with _PLOTTING, matplotlib.rc_context({"text.parse_math": False}):
            return function(*args, **kwargs)
    return wrapper


def plain_log_ticks(axis):
    """Label a log-scaled matplotlib axis with plain numbers (``0.1``, ``1``, ``10``) instead of mathtext.

    Parameters
    ----------
    axis : matplotlib.axis.Axis
        For example ``ax.xaxis``.

    Returns
    -------
    None

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> ax.set_xscale("log")
    >>> plain_log_ticks(ax.xaxis)
    >>> plt.close(fig)
    """
    from matplotlib.ticker import FuncFormatter, NullFormatter

    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(NullFormatter())
