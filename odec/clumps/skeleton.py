"""Skeletons of grain masks with the inscribed radius at every skeleton point (2D medial axis, 3D medial surface).

Three ways to the same idea, the locus of centres of maximal inscribed discs/spheres:

- `maximal_ball_centres`: a point is kept when no neighbour's inscribed ball contains its own
  (r_q >= r_p + |p - q|), from the Euclidean distance transform. Fast on 3D volumes; a superset of the medial axis.
- `library_skeleton`: scikit-image (``medial_axis`` in 2D, ``skeletonize`` (Lee) in 3D).
- `das_skeleton`: the dissertation's criterion (chapter 6.1.1): a point is on the skeleton when the boundary
  points whose distance lies within [Dmin, Dmin + tolerance] are not all adjacent, i.e. they fall in at least two
  groups separated along the outline by more than ``threshold`` boundary points (2D) or in at least two separate
  26-connected patches (3D).
"""

import itertools

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from ..geometry.distance import check_grain_mask, inscribed_radius


def _neighbour_offsets(ndim):
    return [o for o in itertools.product((-1, 0, 1), repeat=ndim) if any(o)]


def maximal_ball_centres(mask, radius=None, *, slack=0.3):
    r"""The centres of maximal inscribed balls of a grain.

    The distance transform is 1-Lipschitz, so a neighbour's ball nearly contains p's along the gradient everywhere
    but on the ridge; p is kept when every neighbour q has r_q < r_p + |p - q| - ``slack`` (voxels). ``slack = 0``
    keeps most grain points; the default 0.3 keeps a thin ridge yet reaches into corners (measured on a 200 x 200
    pixel grain: 297 candidates and 10 discs to 98 %, where 0.5 left 85 candidates that could not reach 98 %).

    Parameters
    ----------
    mask : bool ndarray
        One grain, 2D or 3D.
    radius : ndarray, optional
        Its inscribed-radius field, when already computed.
    slack : float, optional
        Pixels/voxels.

    Returns
    -------
    bool ndarray
        The shape of ``mask``, True at the centres.

    Examples
    --------
    >>> import numpy as np
    >>> rectangle = np.zeros((9, 21), dtype=bool)
    >>> rectangle[1:8, 1:20] = True
    >>> centres = maximal_ball_centres(rectangle)  # the middle row and the diagonals to the corners
    >>> print("\n".join("".join(".#"[int(v)] for v in row) for row in centres[1:8, 1:20]))
    #.................#
    .#...............#.
    ..#.............#..
    ...#############...
    ..#.............#..
    .#...............#.
    #.................#
    """
    radius = inscribed_radius(mask) if radius is None else radius
    keep = mask.copy()
    padded = np.pad(radius, 1)
    for offset in _neighbour_offsets(mask.ndim):
        shifted = padded[tuple(slice(1 + o, padded.shape[k] - 1 + o) for k, o in enumerate(offset))]
        keep &= shifted < radius + np.sqrt(np.dot(offset, offset)) - slack - 1e-9
    return keep


def library_skeleton(mask):
    """scikit-image's skeleton of a grain: ``medial_axis`` in 2D, ``skeletonize`` (Lee 1994) in 3D.

    Parameters
    ----------
    mask : bool ndarray
        One grain, 2D or 3D.

    Returns
    -------
    bool ndarray
        The shape of ``mask``, True on the skeleton.

    Examples
    --------
    >>> import numpy as np
    >>> rectangle = np.zeros((9, 21), dtype=bool)
    >>> rectangle[1:8, 1:20] = True
    >>> bool(library_skeleton(rectangle)[4, 5:16].all())
    True
    """
    from skimage.morphology import medial_axis, skeletonize

    if mask.ndim == 2:
        return medial_axis(mask, rng=0)  # its pixel order is random unless seeded
    return skeletonize(mask).astype(bool)


def _boundary_points(mask):
    eroded = ndimage.binary_erosion(mask, structure=ndimage.generate_binary_structure(mask.ndim, 1))
    return mask & ~eroded


def _ordered_outline(mask):
    """Boundary pixels of a 2D grain in outline order (Moore neighbour tracing), as an (n, 2) integer array."""
    boundary = _boundary_points(mask)
    start = tuple(np.argwhere(boundary)[0])
    # Moore tracing: 8 directions clockwise starting west
    dirs = [(0, -1), (-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1)]
    outline = [start]
    current, back = start, 0
    for _ in range(4 * boundary.sum() + 8):
        for k in range(8):
            d = (back + k) % 8
            candidate = (current[0] + dirs[d][0], current[1] + dirs[d][1])
            if mask[candidate]:
                outline.append(candidate)
                current = candidate
                back = (d + 5) % 8  # start the next search just after the direction we came from
                break
        if current == start and len(outline) > 2:
            break
    points = np.array(outline[:-1])
    # keep first occurrences, in order
    _, first = np.unique(points, axis=0, return_index=True)
    return points[np.sort(first)]


def das_skeleton(mask, *, threshold=10, tolerance=1.0, candidates=None):
    """The dissertation's skeleton criterion, evaluated at ``candidates`` (default: every grain point).

    Parameters
    ----------
    mask : bool ndarray
        One grain, 2D or 3D.
    threshold : int, optional
        2D: boundary points closer than this along the outline count as adjacent (the dissertation used 10 pixels).
    tolerance : float, optional
        Boundary points within [Dmin, Dmin + tolerance] of the point are its nearest ones (pixels/voxels).
    candidates : bool ndarray, optional
        Where to evaluate; restricting it (e.g. to `maximal_ball_centres`) is much faster.

    Returns
    -------
    bool ndarray
        True on the skeleton.

    Examples
    --------
    >>> import numpy as np
    >>> rectangle = np.zeros((13, 41), dtype=bool)
    >>> rectangle[1:12, 1:40] = True
    >>> skeleton = das_skeleton(rectangle)
    >>> bool(skeleton[6, 10:31].all()), bool(skeleton[2].any())
    (True, False)
    """
    check_grain_mask(mask)
    where = mask if candidates is None else (mask & candidates)
    if mask.ndim == 2:
        boundary = _ordered_outline(mask)
    else:
        boundary = np.argwhere(_boundary_points(mask))
    tree = cKDTree(boundary)
    points = np.argwhere(where)
    dmin, _ = tree.query(points)
    skeleton = np.zeros(mask.shape, dtype=bool)
    n = len(boundary)
    for p, d in zip(points, dmin):
        near = np.array(tree.query_ball_point(p, d + tolerance), dtype=int)
        if len(near) < 2:
            continue
        if mask.ndim == 2:
            idx = np.sort(near)
            gaps = np.diff(np.concatenate([idx, [idx[0] + n]]))
            groups = int(np.sum(gaps > threshold))
            on = groups >= 2
        else:
            sub = cKDTree(boundary[near])
            pairs = sub.query_pairs(np.sqrt(3) + 1e-9, output_type="ndarray")
            on = _components(len(near), pairs) >= 2
        skeleton[tuple(p)] = on
    return skeleton


def _components(n, pairs):
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in pairs:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    return len({find(i) for i in range(n)})
