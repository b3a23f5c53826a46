"""Checks shared by every entry point: numbers that must be finite and positive, text safe for scripts."""

import math
import re

from .errors import InputError

def positive_number(name, value, *, allow_zero=False):
    """Return ``value`` as a float, or raise InputError naming ``name`` if it is not finite and > 0."""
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
    """Return ``value`` as a float in the closed interval [low, high], or raise InputError."""
    number = positive_number(name, value, allow_zero=True) if low >= 0 else float(value)
    if not (math.isfinite(number) and low <= number <= high):
        raise InputError(f"{name} must lie in [{low}, {high}], got {value!r}")
    return number


def positive_integer(name, value):
    """Return ``value`` as an int >= 1, or raise InputError naming ``name``."""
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
    """Return ``value`` as text if it holds no control character (newline, tab, NUL, escape ...)."""
    text = str(value)
    bad = _CONTROL.search(text)
    if bad:
        raise InputError(f"{name} holds a control character {bad.group()!r}: {text!r}")
    return text
