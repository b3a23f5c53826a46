"""Checks and helpers shared by the 2D and 3D grain loaders: grid steps, binary masks, cropping, skipped regions."""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..validation import positive_number

#: A pixel or voxel larger than this (mm) is a units mistake (micrometres given as millimetres): sand is 0.06-2 mm.
MAX_GRID_STEP_MM = 5.0


def grid_step(value, name, kind):
    """``value`` as a pixel or voxel size in mm, refusing NaN, <= 0 and sizes no sand image has.

    Parameters
    ----------
    value : float or str
        The size (mm).
    name : str
        The image or scan it belongs to, for the message.
    kind : str
        ``"pixel"`` or ``"voxel"``.

    Returns
    -------
    float
        The size (mm).

    Raises
    ------
    InputError
        Naming ``name``: not a positive finite number, or above `MAX_GRID_STEP_MM` (micrometres given as mm).

    Examples
    --------
    >>> grid_step("0.0125", "grains.png", "pixel")
    0.0125
    >>> grid_step(12.5, "grains.png", "pixel")
    Traceback (most recent call last):
    ...
    odec.errors.InputError: pixel size of grains.png is 12.5 mm: larger than a sand grain; give it in mm (1 um = 0.001 mm)
    """
    h = positive_number(f"{kind} size (mm) of {name}", value)
    if h > MAX_GRID_STEP_MM:
        raise InputError(f"{kind} size of {name} is {h:g} mm: larger than a sand grain; give it in mm "
                         f"(1 um = 0.001 mm)")
    return h


def numeric_array(array, name, ndim, *, kinds="numeric or boolean"):
    """``array`` as a ``ndim``-D numpy array of finite numbers (or booleans), or InputError naming ``name``.

    Parameters
    ----------
    array : array_like
    name : str
        What the array is, for the message.
    ndim : int
        The number of dimensions it must have.
    kinds : str, optional
        What it may hold, for the message on a wrong dtype.

    Returns
    -------
    ndarray
        ``array`` itself when it already is one (no copy).

    Raises
    ------
    InputError
        Naming ``name``: wrong number of dimensions, empty, not numeric, or NaN/infinite values.

    Examples
    --------
    >>> numeric_array([[0, 1], [1, 1]], "mask", 2).shape
    (2, 2)
    >>> numeric_array([[0, float("nan")]], "mask", 2)
    Traceback (most recent call last):
    ...
    odec.errors.InputError: mask holds NaN or infinite values
    """
    array = np.asarray(array)
    if array.ndim != ndim:
        raise InputError(f"{name} must be a {ndim}D array, got {array.ndim} dimension(s) of shape {array.shape}")
    if array.size == 0:
        raise InputError(f"{name} is an empty array")
    if array.dtype != bool:
        if not np.issubdtype(array.dtype, np.number):
            raise InputError(f"{name} must be {kinds}, got dtype {array.dtype}")
        if not np.all(np.isfinite(array)):
            raise InputError(f"{name} holds NaN or infinite values")
    return array


def binary_mask(array, name, ndim, *, hint):
    """``array`` as a boolean ``ndim``-D mask: booleans, or numbers that are all 0 or 1.

    Parameters
    ----------
    array : array_like
    name : str
        What the array is, for the message.
    ndim : int
        The number of dimensions it must have.
    hint : str
        What to do with a grey image instead (ends the message).

    Returns
    -------
    ndarray of bool

    Raises
    ------
    InputError
        Naming ``name``: as `numeric_array`, or values other than 0 and 1.

    Examples
    --------
    >>> binary_mask([[0, 1], [1, 1]], "mask", 2, hint="segment it first").dtype
    dtype('bool')
    >>> binary_mask([[0, 7]], "mask", 2, hint="segment it first")
    Traceback (most recent call last):
    ...
    odec.errors.InputError: mask must be boolean or 0/1; it holds [0, 7]... (segment it first)
    """
    array = numeric_array(array, name, ndim, kinds="boolean or 0/1")
    if array.dtype != bool:
        values = np.unique(array)
        if not np.all(np.isin(values, (0, 1))):
            raise InputError(f"{name} must be boolean or 0/1; it holds {values[:5].tolist()}... ({hint})")
        array = array.astype(bool)
    return array


def crop_padded(mask, pad=2):
    """The mask cropped to its grain's bounding box plus ``pad`` background all round.

    Parameters
    ----------
    mask : ndarray of bool
        2D or 3D, with at least one True element.
    pad : int, optional
        Background pixels (voxels) added on every side.

    Returns
    -------
    cropped : ndarray of bool
    offset : tuple of int
        Index in ``mask`` of the cropped array's first element (negative where the padding reaches beyond it).

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((6, 6), bool)
    >>> mask[2:4, 2:5] = True
    >>> cropped, offset = crop_padded(mask, pad=1)
    >>> cropped.shape, offset
    ((4, 5), (1, 1))
    """
    lo, hi = [], []
    for k in range(mask.ndim):
        index = np.flatnonzero(mask.any(axis=tuple(a for a in range(mask.ndim) if a != k)))
        lo.append(int(index[0]))
        hi.append(int(index[-1]) + 1)
    cropped = mask[tuple(slice(a, b) for a, b in zip(lo, hi))]
    return np.pad(cropped, pad), tuple(v - pad for v in lo)


@dataclass(frozen=True)
class SkippedGrain:
    """A labelled region that did not become a grain, and why."""

    source: str
    label: int
    size: int  # pixels (2D) or voxels (3D)
    reason: str  # e.g. "touches the image border", "fewer than N pixels"
    bbox: tuple  # lower corner then upper corner (exclusive), in the source's index order
