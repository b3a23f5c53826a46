"""3D shape descriptors (dissertation chapter 2.1.2) on voxel masks; pure functions, lengths in voxels.

The surface is the 0.5 iso-surface (marching cubes) of the mask blurred by `SURFACE_BLUR_VOX`. Its area
bias, measured: +0.0 to +0.2 % on spheres of radius 25-50 voxels, -2.2 % at radius 10, -2.9 % on a 60-voxel cube
(whose edges it rounds: Wadell sphericity 0.830 against the exact 0.806). Marching cubes on the raw mask would
overestimate a sphere's area by 8.8 % (the staircase) and be exact on the cube's faces.
"""

import numpy as np
from scipy import ndimage

from ..errors import InputError

SURFACE_BLUR_VOX = 1.0


def surface_mesh(mask, *, step=1):
    """The grain's surface: the 0.5 iso-surface (marching cubes) of the mask blurred by `SURFACE_BLUR_VOX`.

    Parameters
    ----------
    mask : (Z, Y, X) bool ndarray
        The grain.
    step : int, optional
        Marching-cubes step; > 1 marches on a coarser grid (fewer triangles, for pictures).

    Returns
    -------
    vertices : (V, 3) ndarray
        Index coordinates of ``mask`` (voxels).
    faces : (F, 3) int ndarray
        Triangles, wound so that their normals point outwards.

    Examples
    --------
    >>> import numpy as np
    >>> zz, yy, xx = np.mgrid[:41, :41, :41]
    >>> ball = (xx - 20) ** 2 + (yy - 20) ** 2 + (zz - 20) ** 2 <= 15 ** 2
    >>> vertices, faces = surface_mesh(ball)
    >>> area, volume = mesh_area_volume(vertices, faces)
    >>> round(float(volume / ball.sum()), 2), round(wadell_sphericity(volume, area), 3)
    (0.98, 0.997)
    """
    from skimage.measure import marching_cubes

    pad = 3
    blurred = ndimage.gaussian_filter(np.pad(mask, pad).astype(np.float32), SURFACE_BLUR_VOX)
    vertices, faces, _, _ = marching_cubes(blurred, 0.5, step_size=int(step))
    vertices -= pad
    faces = faces[:, ::-1]  # scikit-image's faces wind inwards for a bright object
    return vertices, faces


def mesh_area_volume(vertices, faces):
    """Surface area and enclosed volume of a closed triangle mesh (divergence theorem).

    Parameters
    ----------
    vertices : (V, 3) ndarray
        Vertex coordinates (length unit L).
    faces : (F, 3) int ndarray
        Triangles wound with outward normals.

    Returns
    -------
    area : float
        L^2.
    volume : float
        L^3; negative when the faces wind inwards.

    Examples
    --------
    A unit cube as 12 triangles:

    >>> import trimesh
    >>> cube = trimesh.creation.box()
    >>> mesh_area_volume(cube.vertices, cube.faces)
    (6.0, 1.0)
    """
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1).sum()
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return float(area), float(volume)


def principal_axes(mask):
    """Centroid and principal axes of a voxel mask, from the covariance of its voxel coordinates.

    Parameters
    ----------
    mask : (Z, Y, X) bool ndarray
        The grain.

    Returns
    -------
    centre : (3,) ndarray
        Index coordinates (voxels).
    axes : (3, 3) ndarray
        Unit vectors as rows, from the largest spread to the smallest.
    variances : (3,) ndarray
        The covariance eigenvalues (voxels^2; each voxel a unit cube, + 1/12 per axis), largest first.

    Examples
    --------
    >>> import numpy as np
    >>> box = np.zeros((10, 20, 40), dtype=bool)
    >>> box[2:8, 2:18, 2:38] = True
    >>> centre, axes, variances = principal_axes(box)
    >>> centre.tolist(), np.abs(axes[0]).round(6).tolist(), variances.round(3).tolist()
    ([4.5, 9.5, 19.5], [0.0, 0.0, 1.0], [108.0, 21.333, 3.0])
    """
    points = np.argwhere(mask).astype(float)
    centre = points.mean(axis=0)
    cov = np.cov((points - centre).T, bias=True) + np.eye(3) / 12.0
    values, vectors = np.linalg.eigh(cov)
    order = np.argsort(values)[::-1]
    return centre, vectors[:, order].T, values[order]


def principal_dimensions(vertices, centre, axes):
    """Extents of a surface along three principal axes, sorted: L >= I >= S.

    Parameters
    ----------
    vertices : (V, 3) ndarray
        Surface vertices (voxels, or any length unit).
    centre : (3,) ndarray
        Origin of the axes.
    axes : (3, 3) ndarray
        Unit axes as rows (:func:`principal_axes`).

    Returns
    -------
    tuple of float
        (L, I, S) in the unit of ``vertices``.

    Examples
    --------
    >>> import numpy as np
    >>> corners = np.array([[x, y, z] for x in (0, 4) for y in (0, 2) for z in (0, 1)], dtype=float)
    >>> principal_dimensions(corners, corners.mean(axis=0), np.eye(3))
    (4.0, 2.0, 1.0)
    """
    extents = np.ptp((vertices - centre) @ axes.T, axis=0)
    return tuple(float(v) for v in np.sort(extents)[::-1])


def lees_sphericity(p, q):
    """Lees' sphericity psi from the flatness and elongation ratios (equation 2.11).

    Parameters
    ----------
    p : float
        Flatness S / I (dimensionless, in (0, 1]).
    q : float
        Elongation I / L (dimensionless, in (0, 1]).

    Returns
    -------
    float
        Dimensionless; the formula as printed gives 0.956, not 1, at p = q = 1.

    Examples
    --------
    >>> round(lees_sphericity(1.0, 1.0), 3), round(lees_sphericity(0.5, 0.5), 3)
    (0.956, 0.742)
    """
    return float(12.8 * np.cbrt(p * p * q) / (1 + p * (1 + q) + 6 * np.sqrt(1 + p * p * (1 + q * q))))


def wadell_sphericity(volume, area):
    """Wadell's (1932) sphericity: surface of the sphere of equal volume over the surface, pi^(1/3) (6V)^(2/3) / A.

    Parameters
    ----------
    volume : float
        L^3.
    area : float
        L^2, in the same length unit.

    Returns
    -------
    float
        Dimensionless; 1 for a sphere, 0.806 for a cube.

    Examples
    --------
    >>> round(wadell_sphericity(1.0, 6.0), 3)
    0.806
    """
    return float(np.pi ** (1 / 3) * (6 * volume) ** (2 / 3) / area)


def _ball_through(support):
    """Smallest sphere with every point of ``support`` (1-4 points) on its surface."""
    s = np.asarray(support, dtype=float)
    if len(s) == 1:
        return s[0], 0.0
    if len(s) == 2:
        return (s[0] + s[1]) / 2, float(np.linalg.norm(s[0] - s[1]) / 2)
    a = s[1:] - s[0]
    rhs = 0.5 * (a * a).sum(axis=1)
    matrix = a
    if len(s) == 3:  # the centre lies in the plane of the three points
        matrix = np.vstack([a, np.cross(a[0], a[1])])
        rhs = np.append(rhs, 0.0)
    try:
        offset = np.linalg.solve(matrix, rhs)
    except np.linalg.LinAlgError:  # collinear or coplanar support: the widest pair decides
        pairs = [(i, j) for i in range(len(s)) for j in range(i)]
        i, j = max(pairs, key=lambda ij: np.linalg.norm(s[ij[0]] - s[ij[1]]))
        return _ball_through([s[i], s[j]])
    return s[0] + offset, float(np.linalg.norm(offset))


def minimum_enclosing_sphere(points, *, seed=0):
    """The smallest sphere holding a set of points (Welzl's algorithm in its iterative form).

    Expected linear time on a random order; the search for the next point outside is vectorised. For large point
    sets, :func:`enclosing_sphere` is faster.

    Parameters
    ----------
    points : (N, 3) array_like
        Points (length unit L).
    seed : int, optional
        Seed of the random order.

    Returns
    -------
    centre : (3,) ndarray
        L.
    radius : float
        L.

    Examples
    --------
    >>> import numpy as np
    >>> centre, radius = minimum_enclosing_sphere(np.eye(3))
    >>> centre.round(4).tolist(), round(radius, 4)
    ([0.3333, 0.3333, 0.3333], 0.8165)
    """
    pts = np.asarray(points, dtype=float)
    pts = pts[np.random.default_rng(seed).permutation(len(pts))]

    def next_outside(ball, start, stop):
        if stop <= start:
            return -1
        distance = np.linalg.norm(pts[start:stop] - ball[0], axis=1)
        hits = np.flatnonzero(distance > ball[1] * (1 + 1e-9) + 1e-12)
        return int(start + hits[0]) if hits.size else -1

    def grow(support, stop):
        ball = _ball_through(support)
        if len(support) == 4:
            return ball
        k = next_outside(ball, 0, stop)
        while k >= 0:
            ball = grow(support + [pts[k]], k)
            k = next_outside(ball, k + 1, stop)
        return ball

    ball = _ball_through([pts[0]])
    k = next_outside(ball, 1, len(pts))
    while k >= 0:
        ball = grow([pts[k]], k)
        k = next_outside(ball, k + 1, len(pts))
    return ball


def enclosing_sphere(points, *, core=64, seed=0):
    """The smallest sphere holding a set of points: Welzl's algorithm on a small core set, grown by the points left
    outside until none is (the ball of a subset that holds every point is the ball of them all).

    Parameters
    ----------
    points : (N, 3) array_like
        Points (length unit L).
    core : int, optional
        Size of the first core set.
    seed : int, optional
        Seed of the core set and of the random order.

    Returns
    -------
    centre : (3,) ndarray
        L.
    radius : float
        L.

    Examples
    --------
    >>> import numpy as np
    >>> points = np.random.default_rng(0).normal(size=(5000, 3))
    >>> points /= np.linalg.norm(points, axis=1)[:, None]
    >>> centre, radius = enclosing_sphere(2 * points + [1, 2, 3])
    >>> bool(np.abs(centre - [1, 2, 3]).max() < 1e-2), round(radius, 2)
    (True, 2.0)
    """
    pts = np.asarray(points, dtype=float)
    if len(pts) <= core:
        return minimum_enclosing_sphere(pts, seed=seed)
    rng = np.random.default_rng(seed)
    subset = rng.choice(len(pts), core, replace=False)
    while True:
        centre, radius = minimum_enclosing_sphere(pts[subset], seed=seed)
        distance = np.linalg.norm(pts - centre, axis=1)
        outside = np.flatnonzero(distance > radius * (1 + 1e-9) + 1e-12)
        if outside.size == 0:
            return centre, radius
        worst = outside[np.argsort(distance[outside])[-core:]]
        subset = np.union1d(subset, worst)


def krumbein_sphericity(volume, hull_points):
    """Krumbein's (1941) volume sphericity: the grain's volume over that of its smallest circumscribing sphere.

    Parameters
    ----------
    volume : float
        The grain's volume (L^3).
    hull_points : (N, 3) array_like
        Points of its surface or convex hull (L).

    Returns
    -------
    float
        Dimensionless; 1 for a sphere.

    Examples
    --------
    A unit cube inside its circumscribed sphere (radius sqrt(3) / 2):

    >>> import numpy as np
    >>> corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    >>> round(krumbein_sphericity(1.0, corners), 3)
    0.368
    """
    _, radius = enclosing_sphere(hull_points)
    return float(volume / (4 / 3 * np.pi * radius ** 3))


def intercept_sphericity(length, width, thickness):
    """Krumbein's (1941) intercept sphericity (I S / L^2)^(1/3) of the long, intermediate and short extents.

    Parameters
    ----------
    length, width, thickness : float
        L >= I >= S, in one length unit.

    Returns
    -------
    float
        Dimensionless; 1 for a sphere, (b c / a^2)^(1/3) for an ellipsoid of semi-axes a >= b >= c.

    Raises
    ------
    InputError
        When ``length`` is not positive or an extent is negative.

    Examples
    --------
    >>> round(intercept_sphericity(2.0, 1.0, 1.0), 4)
    0.63
    """
    if not length > 0 or width < 0 or thickness < 0:
        raise InputError(f"principal extents must be positive, got {length!r}, {width!r}, {thickness!r}")
    return float(np.cbrt(width * thickness / (length * length)))


def projection_masks(mask, axes, centre):
    """The grain's silhouettes along each principal axis: three 2D masks at the voxel pitch.

    Each surface voxel is split into 8 sub-points that are projected onto the plane normal to the axis; the
    silhouette is their footprint with holes filled.

    Parameters
    ----------
    mask : (Z, Y, X) bool ndarray
        The grain.
    axes : (3, 3) ndarray
        Unit axes as rows (:func:`principal_axes`).
    centre : (3,) ndarray
        The grain's centroid (voxels).

    Returns
    -------
    list of three 2D bool ndarray
        The silhouettes seen along axes 0, 1 and 2, one pixel per voxel.

    Examples
    --------
    >>> import numpy as np
    >>> zz, yy, xx = np.mgrid[:41, :41, :41]
    >>> ball = (xx - 20) ** 2 + (yy - 20) ** 2 + (zz - 20) ** 2 <= 15 ** 2
    >>> centre, axes, _ = principal_axes(ball)
    >>> [round(float(m.sum()) / (np.pi * 15 ** 2), 2) for m in projection_masks(ball, axes, centre)]
    [1.0, 1.0, 1.0]
    """
    surface = mask & ~ndimage.binary_erosion(mask)
    points = np.argwhere(surface).astype(float) - centre
    offsets = np.array([[dx, dy, dz] for dx in (-0.25, 0.25) for dy in (-0.25, 0.25) for dz in (-0.25, 0.25)])
    points = (points[:, None, :] + offsets[None]).reshape(-1, 3)
    masks = []
    for k in range(3):
        u, v = [axes[j] for j in range(3) if j != k]
        pu, pv = points @ u, points @ v
        iu = np.floor(pu - pu.min()).astype(int) + 2
        iv = np.floor(pv - pv.min()).astype(int) + 2
        image = np.zeros((iu.max() + 3, iv.max() + 3), dtype=bool)
        image[iu, iv] = True
        image = ndimage.binary_fill_holes(ndimage.binary_closing(image, iterations=1))
        masks.append(image)
    return masks


def star_shape_violations(mask, centre, *, samples=24, tolerance=1.0):
    """Fraction of surface voxels whose straight segment to ``centre`` leaves the grain (0 for a star shape).

    Each segment is sampled at ``samples`` points; a point counts as outside only when it lies beyond the grain
    dilated by ``tolerance`` voxels (3 x 3 x 3 cross steps), so the voxel staircase alone never makes a grain
    non-star-shaped.

    Parameters
    ----------
    mask : (Z, Y, X) bool ndarray
        The grain.
    centre : (3,) array_like
        The centre seen from (voxels).
    samples : int, optional
        Points per segment.
    tolerance : float, optional
        Voxels.

    Returns
    -------
    float
        Dimensionless, in [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> zz, yy, xx = np.mgrid[:41, :41, :41]
    >>> ball = (xx - 20) ** 2 + (yy - 20) ** 2 + (zz - 20) ** 2 <= 15 ** 2
    >>> star_shape_violations(ball, (20, 20, 20))
    0.0
    """
    surface = np.argwhere(mask & ~ndimage.binary_erosion(mask)).astype(float)
    if len(surface) == 0:
        return 0.0
    far_outside = ndimage.binary_dilation(mask, iterations=int(np.ceil(tolerance)), border_value=0) == 0
    ray = surface - centre
    fractions = np.linspace(0.0, 1.0, samples)[None, :, None]
    index = np.rint(centre + fractions * ray[:, None, :]).astype(int)
    for axis in range(3):
        np.clip(index[..., axis], 0, mask.shape[axis] - 1, out=index[..., axis])
    outside = far_outside[index[..., 0], index[..., 1], index[..., 2]]
    return float(np.mean(outside.any(axis=1)))


def check_volume_mask(mask, name="grain"):
    """The mask itself, if it is a 3D boolean array.

    Parameters
    ----------
    mask : ndarray
        Candidate grain mask.
    name : str, optional
        The grain's name, for the message.

    Returns
    -------
    ndarray
        ``mask``.

    Raises
    ------
    InputError
        Naming ``name``, when ``mask`` is not 3D or not boolean.

    Examples
    --------
    >>> import numpy as np
    >>> check_volume_mask(np.zeros((2, 2, 2), dtype=bool)).shape
    (2, 2, 2)
    """
    if mask.ndim != 3 or mask.dtype != bool:
        raise InputError(f"{name}: expected a 3D boolean mask, got {mask.ndim}D {mask.dtype}")
    return mask
