"""Distance transforms of grain masks: the inscribed radius at every grain point, and the mask checks they need.

Shared by grains (inscribed sizes), descriptors (erosion-dilation texture) and clumps (skeletons, coverage).
"""

import numpy as np
from scipy import ndimage

from ..errors import InputError


def check_grain_mask(mask, *, name="mask"):
    """The mask itself, if it is a boolean 2D or 3D array holding one connected grain clear of the border.

    Parameters
    ----------
    mask : ndarray
        Candidate grain mask (True inside).
    name : str, optional
        What the mask is, for messages.

    Returns
    -------
    ndarray
        ``mask``.

    Raises
    ------
    InputError
        Naming ``name``: not an array, not boolean, not 2D or 3D, empty or a single point, touching the border, or
        several grains.

    Examples
    --------
    >>> import numpy as np
    >>> grain = np.zeros((5, 5), dtype=bool)
    >>> grain[1:4, 1:4] = True
    >>> int(check_grain_mask(grain).sum())
    9
    >>> check_grain_mask(np.ones((5, 5), dtype=bool))
    Traceback (most recent call last):
    ...
    odec.errors.InputError: mask: the grain touches the array border; pad it with background (numpy.pad(mask, 1)) so its boundary is known
    """
    if not isinstance(mask, np.ndarray):
        raise InputError(f"{name} must be a numpy array, got {type(mask).__name__}")
    if mask.dtype != bool:
        raise InputError(f"{name} must be boolean (True inside the grain), got dtype {mask.dtype}")
    if mask.ndim not in (2, 3):
        raise InputError(f"{name} must be 2D or 3D, got {mask.ndim} dimensions")
    count = int(mask.sum())
    if count == 0:
        raise InputError(f"{name} is empty: no grain pixel/voxel")
    if count < 2:
        raise InputError(f"{name} holds a single pixel/voxel, too small to describe")
    for axis in range(mask.ndim):
        if mask.take(0, axis=axis).any() or mask.take(-1, axis=axis).any():
            raise InputError(f"{name}: the grain touches the array border; pad it with background "
                             f"(numpy.pad(mask, 1)) so its boundary is known")
    _, components = ndimage.label(mask, structure=np.ones((3,) * mask.ndim))
    if components != 1:
        raise InputError(f"{name} holds {components} separate grains; give one grain at a time")
    return mask


def inscribed_radius(mask):
    """Euclidean distance from every grain point to the nearest background point centre.

    Uses the ``edt`` package when it is installed (ten times faster than SciPy on 3D volumes, but in float32), else
    SciPy. Squared distances between lattice points are integers, so the result is snapped to sqrt(integer): exact,
    and the same with either library.

    Parameters
    ----------
    mask : bool ndarray
        2D or 3D.

    Returns
    -------
    ndarray
        Float64, the shape of ``mask``, in pixels or voxels (0 outside the grain).

    Examples
    --------
    >>> import numpy as np
    >>> grain = np.zeros((7, 7), dtype=bool)
    >>> grain[1:6, 1:6] = True
    >>> inscribed_radius(grain)[3, 1:6].tolist()
    [1.0, 2.0, 3.0, 2.0, 1.0]
    """
    return snap_to_lattice(raw_distance(mask))


def raw_distance(mask):
    """The Euclidean distance transform of a mask, from ``edt`` (float32) when installed, else SciPy's.

    Parameters
    ----------
    mask : bool ndarray
        2D or 3D.

    Returns
    -------
    ndarray
        Pixels or voxels, not snapped to the lattice (see `inscribed_radius`).

    Examples
    --------
    >>> import numpy as np
    >>> float(raw_distance(np.pad(np.ones((3, 3), dtype=bool), 1)).max())
    2.0
    """
    try:
        import edt
    except ImportError:
        return ndimage.distance_transform_edt(mask)
    return edt.edt(np.ascontiguousarray(mask, dtype=np.uint8), black_border=False, parallel=1)


def snap_to_lattice(distance):
    """Distances between lattice points as sqrt(integer): exact, whichever library computed them.

    Parameters
    ----------
    distance : array_like
        Distances between lattice points (pixels or voxels), possibly in float32.

    Returns
    -------
    ndarray
        Float64.

    Examples
    --------
    >>> import numpy as np
    >>> bool(snap_to_lattice(np.float32(np.sqrt(2))) == np.sqrt(2))
    True
    """
    distance = np.asarray(distance, dtype=np.float64)
    return np.sqrt(np.rint(distance * distance))
