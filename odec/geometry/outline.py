"""Outlines of 2D grains as closed polygons, and the polygon geometry every descriptor shares.

Coordinates are in pixel units of the grain's mask, x = column and y = row. Every outline returned here is oriented
so that its signed area (shoelace formula in these coordinates) is positive, which makes convex corners turn the same
way on every grain.
"""

import numpy as np
from scipy import ndimage

from ..errors import InputError

#: Sub-pixel outline: the 0.5 iso-line of the mask blurred by this Gaussian (pixels). Marching squares on the raw
#: mask traces the pixel staircase and overestimates a disc's perimeter by 5.4 %; after this blur the error is 0.5 %.
OUTLINE_BLUR_PX = 1.0


def polygon_area(points):
    """Signed area of a closed polygon (shoelace formula).

    Parameters
    ----------
    points : (M, 2) ndarray
        Closed polygon, x and y (any length unit L); the last vertex joins the first.

    Returns
    -------
    float
        L^2; positive when the polygon runs counter-clockwise in x-y.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    >>> polygon_area(square), polygon_area(square[::-1])
    (4.0, -4.0)
    """
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x[:-1], y[1:]) - np.dot(y[:-1], x[1:]) + x[-1] * y[0] - y[-1] * x[0])


def polygon_perimeter(points):
    """Length of a closed polygon.

    Parameters
    ----------
    points : (M, 2) ndarray
        Closed polygon, x and y (any length unit L); the last vertex joins the first.

    Returns
    -------
    float
        L.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    >>> polygon_perimeter(square)
    8.0
    """
    step = np.diff(points, axis=0, append=points[:1])
    return float(np.hypot(step[:, 0], step[:, 1]).sum())


def polygon_centroid(points):
    """Area centroid of a closed polygon.

    Parameters
    ----------
    points : (M, 2) ndarray
        Closed polygon, x and y (any length unit L); the last vertex joins the first.

    Returns
    -------
    (2,) ndarray
        x and y (L).

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    >>> polygon_centroid(square).tolist()
    [1.0, 1.0]
    """
    x, y = points[:, 0], points[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)


def polygon_second_moments(points):
    """Central second moments of the area of a closed polygon: the integrals of x^2, y^2 and xy about its centroid.

    Parameters
    ----------
    points : (M, 2) ndarray
        Closed polygon, x and y (any length unit L); the last vertex joins the first.

    Returns
    -------
    ixx, iyy, ixy : float
        L^4 (signs follow the polygon's orientation; positive for a counter-clockwise one).

    Examples
    --------
    A 4 x 2 rectangle: b h^3 / 12 about each axis.

    >>> import numpy as np
    >>> rectangle = np.array([[0, 0], [4, 0], [4, 2], [0, 2]], dtype=float)
    >>> [round(float(m), 4) for m in polygon_second_moments(rectangle)]
    [10.6667, 2.6667, 0.0]
    """
    c = polygon_centroid(points)
    x, y = (points - c).T
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    ixx = ((x * x + x * xn + xn * xn) * cross).sum() / 12.0
    iyy = ((y * y + y * yn + yn * yn) * cross).sum() / 12.0
    ixy = ((x * yn + 2 * x * y + 2 * xn * yn + xn * y) * cross).sum() / 24.0
    return ixx, iyy, ixy


def oriented(points):
    """The polygon with positive signed area: itself, or its vertices reversed.

    Parameters
    ----------
    points : (M, 2) ndarray
        Closed polygon, x and y (any length unit L); the last vertex joins the first.

    Returns
    -------
    (M, 2) ndarray
        Counter-clockwise in x-y.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    >>> polygon_area(oriented(square[::-1]))
    4.0
    """
    return points if polygon_area(points) > 0 else points[::-1].copy()


def trace_outline(mask):
    """The grain's outline: the 0.5 iso-line (marching squares) of its mask blurred by `OUTLINE_BLUR_PX`.

    Sub-pixel, without the staircase of the pixel edges. Where the blur would cut a neck one or two pixels thin
    (the blurred grain falls apart in pieces), the blur is halved, and at last the raw mask's outline is traced
    (8-connected), so the outline always goes round the whole grain.

    Parameters
    ----------
    mask : (H, W) bool array_like
        One grain, with background all round.

    Returns
    -------
    (M, 2) ndarray
        The outline in pixels, x = column and y = row, with positive signed area.

    Raises
    ------
    InputError
        When the mask is empty or its outline has fewer than 3 points.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[:81, :81]
    >>> outline = trace_outline((xx - 40) ** 2 + (yy - 40) ** 2 <= 30 ** 2)
    >>> round(polygon_perimeter(outline) / (2 * np.pi * 30), 2)
    1.0
    """
    from skimage.measure import find_contours

    pad = 4
    padded = np.pad(np.asarray(mask, dtype=bool), pad).astype(np.float32)
    for blur in (OUTLINE_BLUR_PX, 0.5 * OUTLINE_BLUR_PX, 0.0):
        field = ndimage.gaussian_filter(padded, blur) if blur else padded
        if blur and ndimage.label(field > 0.5)[1] > 1:
            continue  # the blur split the grain
        contours = find_contours(field, 0.5, fully_connected="low" if blur else "high")
        break
    if not contours:
        raise InputError("the grain has no outline (empty mask)")
    contour = max(contours, key=len)
    if len(contour) > 1 and np.array_equal(contour[0], contour[-1]):
        contour = contour[:-1]
    if len(contour) < 3:
        raise InputError("the grain's outline has fewer than 3 points")
    points = np.column_stack([contour[:, 1] - pad, contour[:, 0] - pad]).astype(float)
    return oriented(points)


def resample_closed(points, count=None, *, spacing=None, start=0):
    """Points equally spaced along a closed polygon's arc length.

    Parameters
    ----------
    points : (M, 2) ndarray
        Closed polygon, x and y (any length unit L); the last vertex joins the first.
    count : int, optional
        Number of points; or else
    spacing : float, optional
        Their spacing along the arc (L); at least 8 points.
    start : int, optional
        Index of the polygon vertex where the resampled outline begins.

    Returns
    -------
    (count, 2) ndarray

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    >>> resample_closed(square, 8).tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0], [0.0, 2.0], [0.0, 1.0]]
    """
    points = np.roll(points, -int(start), axis=0)
    closed = np.vstack([points, points[:1]])
    steps = np.hypot(*np.diff(closed, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    total = arc[-1]
    if count is None:
        count = max(int(np.ceil(total / spacing)), 8)
    s = np.arange(count) * (total / count)
    return np.column_stack([np.interp(s, arc, closed[:, 0]), np.interp(s, arc, closed[:, 1])])


def convex_hull(points):
    """Vertices of the convex hull of a set of points, in order.

    Parameters
    ----------
    points : (M, 2) ndarray
        Points (L).

    Returns
    -------
    (K, 2) ndarray
        Hull vertices, counter-clockwise.

    Examples
    --------
    >>> import numpy as np
    >>> notched = np.array([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2]], dtype=float)
    >>> len(convex_hull(notched))
    4
    """
    from scipy.spatial import ConvexHull

    return points[ConvexHull(points).vertices]


def rasterize_polygon(rows, cols, shape):
    """Mask of the pixels whose centres lie inside a closed polygon: an even-odd scanline fill in O(pixels +
    crossings), where testing every pixel against every edge would take minutes on fine outlines.

    Parameters
    ----------
    rows, cols : (M,) array_like
        The polygon's vertices, in pixel rows and columns.
    shape : (int, int)
        The mask's shape.

    Returns
    -------
    (H, W) bool ndarray

    Raises
    ------
    InputError
        When the outline is not a closed simple polygon (an odd number of crossings on some row).

    Examples
    --------
    >>> rasterize_polygon([0.5, 0.5, 3.5, 3.5], [0.5, 4.5, 4.5, 0.5], (5, 6)).astype(int)
    array([[0, 0, 0, 0, 0, 0],
           [0, 1, 1, 1, 1, 0],
           [0, 1, 1, 1, 1, 0],
           [0, 1, 1, 1, 1, 0],
           [0, 0, 0, 0, 0, 0]])
    """
    r0, c0 = np.asarray(rows, dtype=float), np.asarray(cols, dtype=float)
    r1, c1 = np.roll(r0, -1), np.roll(c0, -1)
    low, high = np.minimum(r0, r1), np.maximum(r0, r1)
    first = np.ceil(low).astype(np.int64)
    last = np.ceil(high).astype(np.int64)  # rows first .. last - 1 satisfy low <= r < high
    counts = np.clip(last - first, 0, None)
    edge = np.repeat(np.arange(r0.size), counts)
    offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    row = first[edge] + offset
    x = c0[edge] + (row - r0[edge]) * (c1[edge] - c0[edge]) / (r1[edge] - r0[edge])
    order = np.lexsort((x, row))
    row, x = row[order], x[order]
    mask = np.zeros(shape, dtype=bool)
    if row.size < 2:
        return mask
    starts, ends = row[0::2], row[1::2]
    if starts.size != ends.size or np.any(starts != ends):
        raise InputError("the outline is not a closed simple polygon (odd scanline crossings)")
    width = shape[1]
    begin = np.clip(np.ceil(x[0::2]).astype(np.int64), 0, width)
    end = np.clip(np.ceil(x[1::2]).astype(np.int64), 0, width)
    inside = (starts >= 0) & (starts < shape[0]) & (end > begin)
    marks = np.zeros((shape[0], width + 1), dtype=np.int32)
    np.add.at(marks, (starts[inside], begin[inside]), 1)
    np.add.at(marks, (starts[inside], end[inside]), -1)
    mask[:] = np.cumsum(marks, axis=1)[:, :width] > 0
    return mask
