"""Checks shared by every entry point: numbers that must be finite and positive, text safe for scripts."""

import math
import re

from .errors import InputError

def positive_number(name, value, *, allow_zero=False):
    """Return ``value`` as a float, or raise InputError naming ``name`` if it is not finite and > 0.

    Parameters
    ----------
    name : str
        What the value is (with its unit), for the message.
    value : float, int or str
        The value as given; numeric strings are accepted.
    allow_zero : bool, optional
        Accept 0 as well.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Naming ``name``: not a number, NaN or infinite, negative, or zero when ``allow_zero`` is false.

    Examples
    --------
    >>> positive_number("pixel size (mm)", "0.01")
    0.01
    >>> positive_number("pixel size (mm)", float("nan"))
    Traceback (most recent call last):
    ...
    odec.errors.InputError: pixel size (mm) must be finite, got nan
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise InputError(f"{name} must be finite, got {value!r}")
    if number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name} must be {bound}, got {value!r}")
    return number


def number_in_range(name, value, low, high):
    """Return ``value`` as a float in the closed interval [low, high], or raise InputError naming ``name``.

    Parameters
    ----------
    name : str
        What the value is (with its unit), for the message.
    value : float, int or str
    low, high : float
        The bounds, both allowed.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Naming ``name`` and the interval.

    Examples
    --------
    >>> number_in_range("coverage", 0.95, 0.5, 1.0)
    0.95
    >>> number_in_range("coverage", 1.2, 0.5, 1.0)
    Traceback (most recent call last):
    ...
    odec.errors.InputError: coverage must lie in [0.5, 1.0], got 1.2
    """
    number = positive_number(name, value, allow_zero=True) if low >= 0 else float(value)
    if not (math.isfinite(number) and low <= number <= high):
        raise InputError(f"{name} must lie in [{low}, {high}], got {value!r}")
    return number


def positive_integer(name, value):
    """Return ``value`` as an int >= 1, or raise InputError naming ``name``.

    Parameters
    ----------
    name : str
        What the value counts, for the message.
    value : int, float or str
        A whole number; ``3.0`` and ``"3"`` are accepted, ``True`` and ``2.5`` are not.

    Returns
    -------
    int

    Raises
    ------
    InputError
        Naming ``name``: not a whole number, or below 1.

    Examples
    --------
    >>> positive_integer("assemblies", "3")
    3
    >>> positive_integer("assemblies", 2.5)
    Traceback (most recent call last):
    ...
    odec.errors.InputError: assemblies must be a whole number, got 2.5
    """
    if isinstance(value, bool):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a whole number, got {value!r}") from None
    if not math.isfinite(number) or not number.is_integer():
        raise InputError(f"{name} must be a whole number, got {value!r}")
    if number < 1:
        raise InputError(f"{name} must be >= 1, got {value!r}")
    return int(number)


_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def no_control_characters(name, value):
    r"""Return ``value`` as text if it holds no control character (newline, tab, NUL, escape ...).

    Text that reaches a LIGGGHTS script, a file name or a report passes through here, so that no value can end a
    script line early or inject a command.

    Parameters
    ----------
    name : str
        What the text is, for the message.
    value : object
        Converted with ``str``.

    Returns
    -------
    str

    Raises
    ------
    InputError
        Naming ``name`` and the first control character.

    Examples
    --------
    >>> no_control_characters("material", "Daytona Beach")
    'Daytona Beach'
    >>> no_control_characters("material", "sand\nrun 0")
    Traceback (most recent call last):
    ...
    odec.errors.InputError: material holds a control character '\n': 'sand\nrun 0'
    """
    text = str(value)
    bad = _CONTROL.search(text)
    if bad:
        raise InputError(f"{name} holds a control character {bad.group()!r}: {text!r}")
    return text
