"""What every odec plot shares: user text (sample, grain, file and material names) is drawn exactly as typed.

Matplotlib parses text between two ``$`` as mathtext, so a sample called ``$$`` crashed a plot and ``a_$x$`` lost
its dollars. Every plotting function runs under :func:`plain_text`, which switches that parsing off; axes that would
need mathtext for their own tick labels (log scales) get plain number labels from :func:`plain_log_ticks`.
"""

import functools


def plain_text(function):
    """Decorate a plotting function so that no text it draws is parsed as mathtext (``$`` and ``\\`` stay)."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context({"text.parse_math": False}):
            return function(*args, **kwargs)
    return wrapper


def plain_log_ticks(axis):
    """Label a log-scaled matplotlib axis with plain numbers (``0.1``, ``1``, ``10``) instead of mathtext."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(NullFormatter())
