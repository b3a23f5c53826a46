"""Distance transforms of grain masks: the inscribed radius at every grain point, and the mask checks they need.

Shared by grains (inscribed sizes), descriptors (erosion-dilation texture) and clumps (skeletons, coverage).
"""

import numpy as np
from scipy import ndimage

from ..errors import InputError


def check_grain_mask(mask, *, name="mask"):
    """Return ``mask`` if it is a boolean 2D/3D array holding one connected grain that does not touch the border."""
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
    """Euclidean distance (pixels/voxels) from every grain point to the nearest background point centre.

    Uses the ``edt`` package when it is installed (ten times faster than SciPy on 3D volumes, but in float32), else
    SciPy. Squared distances between lattice points are integers, so the result is snapped to sqrt(integer): exact,
    and the same with either library.
    """
    return snap_to_lattice(raw_distance(mask))


def raw_distance(mask):
    """The Euclidean distance transform of ``mask`` from ``edt`` (float32) when installed, else SciPy's."""
    try:
        import edt
    except ImportError:
        return ndimage.distance_transform_edt(mask)
    return edt.edt(np.ascontiguousarray(mask, dtype=np.uint8), black_border=False, parallel=1)


def snap_to_lattice(distance):
    """Distances between lattice points as sqrt(integer): exact, whichever library computed them."""
    distance = np.asarray(distance, dtype=np.float64)
    return np.sqrt(np.rint(distance * distance))
