"""ASCII STL meshes for LIGGGHTS walls, built from axis-aligned rectangles (coordinates in metres)."""

import numpy as np


def rectangle(origin, edge_u, edge_v):
    """Two triangles spanning the rectangle ``origin + s*edge_u + t*edge_v`` for s, t in [0, 1].

    Parameters
    ----------
    origin, edge_u, edge_v : sequence of 3 floats
        A corner and the two edges from it (m).

    Returns
    -------
    list of tuple
        Two triangles, each three 3-vectors, ordered so that the normal is edge_u x edge_v.

    Examples
    --------
    >>> [corner.tolist() for corner in rectangle((0, 0, 0), (1, 0, 0), (0, 2, 0))[0]]
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 2.0, 0.0]]
    """
    o, u, v = (np.asarray(a, dtype=float) for a in (origin, edge_u, edge_v))
    return [(o, o + u, o + u + v), (o, o + u + v, o + v)]


def box_walls(x0, x1, y0, y1, z0, z1):
    """The four vertical walls of the box [x0, x1] x [y0, y1] between heights z0 and z1.

    Parameters
    ----------
    x0, x1, y0, y1 : float
        The box's plan (m).
    z0, z1 : float
        Bottom and top of the walls (m).

    Returns
    -------
    list of tuple
        Eight triangles (two per wall).

    Examples
    --------
    >>> len(box_walls(0, 4e-3, 0, 4e-3, 0, 2e-3))
    8
    """
    h = (0, 0, z1 - z0)
    return (
        rectangle((x0, y0, z0), (x1 - x0, 0, 0), h)
        + rectangle((x0, y1, z0), (x1 - x0, 0, 0), h)
        + rectangle((x0, y0, z0), (0, y1 - y0, 0), h)
        + rectangle((x1, y0, z0), (0, y1 - y0, 0), h)
    )


def flange(x0, x1, y0, y1, z, width):
    """A horizontal frame of ``width`` around the opening [x0, x1] x [y0, y1] at height z.

    It closes the gap beside a box half that moves, so that no grain falls out when the halves are offset.

    Parameters
    ----------
    x0, x1, y0, y1 : float
        The opening (m).
    z : float
        Height (m).
    width : float
        Width of the frame beyond the opening (m).

    Returns
    -------
    list of tuple
        Eight triangles (two per side).

    Examples
    --------
    >>> len(flange(0, 4e-3, 0, 4e-3, 1e-3, 2e-3))
    8
    """
    w = width
    return (
        rectangle((x0 - w, y0 - w, z), (x1 - x0 + 2 * w, 0, 0), (0, w, 0))
        + rectangle((x0 - w, y1, z), (x1 - x0 + 2 * w, 0, 0), (0, w, 0))
        + rectangle((x0 - w, y0, z), (w, 0, 0), (0, y1 - y0, 0))
        + rectangle((x1, y0, z), (w, 0, 0), (0, y1 - y0, 0))
    )


def end_walls(x0, x1, y0, y1, z0, z1):
    """The two vertical walls at x0 and x1 (across y in [y0, y1]) between heights z0 and z1.

    Parameters
    ----------
    x0, x1, y0, y1 : float
        The box's plan (m).
    z0, z1 : float
        Bottom and top of the walls (m).

    Returns
    -------
    list of tuple
        Four triangles.

    Examples
    --------
    >>> len(end_walls(0, 5e-3, 0, 1e-3, 0, 6e-3))
    4
    """
    h = (0, 0, z1 - z0)
    return rectangle((x0, y0, z0), (0, y1 - y0, 0), h) + rectangle((x1, y0, z0), (0, y1 - y0, 0), h)


def end_flanges(x0, x1, y0, y1, z, width):
    """Horizontal strips of ``width`` beyond x0 and x1 at height z (across y in [y0, y1]): the quasi-2D `flange`.

    Parameters
    ----------
    x0, x1, y0, y1 : float
        The opening (m).
    z : float
        Height (m).
    width : float
        Length of each strip beyond the opening (m).

    Returns
    -------
    list of tuple
        Four triangles.

    Examples
    --------
    >>> len(end_flanges(0, 5e-3, 0, 1e-3, 3e-3, 2e-3))
    4
    """
    return (rectangle((x0 - width, y0, z), (width, 0, 0), (0, y1 - y0, 0))
            + rectangle((x1, y0, z), (width, 0, 0), (0, y1 - y0, 0)))


def side_planes(x0, x1, y0, y1, z0, z1):
    """Two vertical planes y = y0 and y = y1 spanning [x0, x1] x [z0, z1]: the faces of a quasi-2D layer.

    Parameters
    ----------
    x0, x1 : float
        Their extent along the shear (m).
    y0, y1 : float
        Their positions (m).
    z0, z1 : float
        Bottom and top (m).

    Returns
    -------
    list of tuple
        Four triangles.

    Examples
    --------
    >>> len(side_planes(0, 5e-3, 0, 1e-3, 0, 6e-3))
    4
    """
    return (rectangle((x0, y0, z0), (x1 - x0, 0, 0), (0, 0, z1 - z0))
            + rectangle((x0, y1, z0), (x1 - x0, 0, 0), (0, 0, z1 - z0)))


def plate(x0, x1, y0, y1, z):
    """A horizontal plate [x0, x1] x [y0, y1] at height z (the base, or the loading platen).

    Parameters
    ----------
    x0, x1, y0, y1 : float
        The plate's plan (m).
    z : float
        Height (m).

    Returns
    -------
    list of tuple
        Two triangles with an upward normal.

    Examples
    --------
    >>> len(plate(0, 4e-3, 0, 4e-3, 0.0))
    2
    """
    return rectangle((x0, y0, z), (x1 - x0, 0, 0), (0, y1 - y0, 0))


def format_ascii_stl(triangles, name="odec"):
    """Render triangles as ASCII STL text with facet normals (the format LIGGGHTS' ``mesh/surface`` reads).

    Parameters
    ----------
    triangles : iterable of (3, 3) array_like
        Each three vertices (m).
    name : str, optional
        The solid's name.

    Returns
    -------
    str

    Examples
    --------
    >>> print("\\n".join(format_ascii_stl(plate(0, 1e-3, 0, 1e-3, 0.0)).splitlines()[:7]))
    solid odec
      facet normal 0 0 1
        outer loop
          vertex 0 0 0
          vertex 0.001 0 0
          vertex 0.001 0.001 0
        endloop
    """
    lines = [f"solid {name}"]
    for a, b, c in triangles:
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        n = n / norm if norm > 0 else n
        lines.append(f"  facet normal {n[0]:.9g} {n[1]:.9g} {n[2]:.9g}")
        lines.append("    outer loop")
        for p in (a, b, c):
            lines.append(f"      vertex {p[0]:.12g} {p[1]:.12g} {p[2]:.12g}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"
