"""Clumps printed in the dissertation (Das, USF; chapter 7.4), typed in as built-in data.

Each entry names its table. Coordinates and radii are in the table's own (normalised) length unit; odec rescales a
clump to the grain size it needs, so only the shape matters. The rows are in the order printed, which is the order the
greedy ODEC algorithm chose them (biggest uncovered volume first).
"""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class BuiltinClump:
    """A clump as printed: ``spheres`` rows are ``(x, y, z, r)``; 2D clumps are discs in the plane z = 0."""

    key: str
    material: str
    dimension: int
    coverage: float
    source: str
    spheres: tuple

    @property
    def centres(self):
        return np.array([row[:3] for row in self.spheres], dtype=float)

    @property
    def radii(self):
        return np.array([row[3] for row in self.spheres], dtype=float)


# Table 7.7 "ODEC Data (3-D) for Michigan Dune Sand Grain (85% Volume Coverage)", particle index 1, 32 spheres.
_TABLE_7_7 = (
    (0.0, -0.177794, 0.400037, 0.594681),  # sphere 1
    (-0.222243, 0.133346, 0.0, 0.556939),  # sphere 2
    (0.133346, 0.62228, -0.400037, 0.440018),  # sphere 3
    (-0.177794, -0.577832, 0.577832, 0.464057),  # sphere 4
    (0.31114, 0.400037, 0.177794, 0.400037),  # sphere 5
    (0.0, 0.355589, -0.533383, 0.440018),  # sphere 6
    (0.177794, -0.177794, -1.066766, 0.28461),  # sphere 7
    (-0.088897, -0.31114, -0.488934, 0.291469),  # sphere 8
    (0.355589, 0.755626, -0.222243, 0.384936),  # sphere 9
    (-0.266691, -0.444486, 0.93342, 0.341416),  # sphere 10
    (0.177794, -0.044449, 0.400037, 0.537074),  # sphere 11
    (-0.133346, -0.222243, 0.400037, 0.581241),  # sphere 12
    (0.088897, -0.266691, -0.222243, 0.314299),  # sphere 13
    (0.0, -0.400037, -0.844523, 0.239363),  # sphere 14
    (0.133346, 0.444486, -0.711177, 0.358356),  # sphere 15
    (0.31114, 1.066766, -0.222243, 0.273999),  # sphere 16
    (-0.355589, -0.177794, -0.044449, 0.39756),  # sphere 17
    (-0.177794, 0.62228, -0.400037, 0.332623),  # sphere 18
    (0.133346, 0.088897, -0.93342, 0.255338),  # sphere 19
    (0.222243, 0.044449, 0.62228, 0.400037),  # sphere 20
    (-0.355589, 0.0, 0.444486, 0.39756),  # sphere 21
    (-0.177794, -0.711177, 0.62228, 0.400037),  # sphere 22
    (-0.400037, -0.666729, 1.022317, 0.239363),  # sphere 23
    (0.31114, -0.444486, 0.355589, 0.314299),  # sphere 24
    (0.400037, 0.666729, 0.222243, 0.27037),  # sphere 25
    (-0.133346, -0.31114, 0.666729, 0.480785),  # sphere 26
    (0.266691, 0.577832, -0.666729, 0.323591),  # sphere 27
    (-0.044449, 0.93342, -0.400037, 0.239363),  # sphere 28
    (-0.355589, -0.444486, 0.177794, 0.332623),  # sphere 29
    (-0.533383, 0.177794, -0.044449, 0.332623),  # sphere 30
    (0.0, -0.400037, -1.155663, 0.183266),  # sphere 31
    (0.266691, -0.044449, -1.200112, 0.208482),  # sphere 32
)

# Table 7.8 "ODEC Data (3-D) for Daytona Beach Sand Grain (85% Volume Coverage)", particle index 1, 39 spheres.
_TABLE_7_8 = (
    (0.371605, 0.222963, 0.371605, 0.532057),  # sphere 1
    (-0.07432, -0.03716, -0.22296, 0.501323),  # sphere 2
    (-0.11148, 0.074321, 0.891852, 0.442819),  # sphere 3
    (0.557408, 0.297284, -0.07432, 0.445926),  # sphere 4
    (-0.29728, -0.26012, 0.334445, 0.395022),  # sphere 5
    (-0.26012, -0.07432, -0.66889, 0.400231),  # sphere 6
    (0.222963, 0.297284, 0.780371, 0.450547),  # sphere 7
    (0.520247, 0.111482, -0.59457, 0.308678),  # sphere 8
    (-0.44593, -0.44593, -0.14864, 0.317499),  # sphere 9
    (-0.37161, -0.1858, 0.74321, 0.378964),  # sphere 10
    (0.0, -0.14864, 0.408766, 0.462645),  # sphere 11
    (-0.33445, -0.33445, -1.07766, 0.262764),  # sphere 12
    (0.780371, 0.334445, 0.222963, 0.360284),  # sphere 13
    (-0.52025, -0.48309, -0.66889, 0.252035),  # sphere 14
    (0.185803, 0.074321, -0.11148, 0.49856),  # sphere 15
    (0.74321, 0.334445, -0.26012, 0.340582),  # sphere 16
    (-0.14864, -0.03716, 1.151976, 0.319667),  # sphere 17
    (0.074321, 0.0, -0.70605, 0.290233),  # sphere 18
    (-0.55741, -0.52025, 0.074321, 0.260124),  # sphere 19
    (0.148642, 0.594568, 0.631729, 0.283006),  # sphere 20
    (-0.66889, -0.44593, 0.594568, 0.200115),  # sphere 21
    (-0.37161, 0.0, -0.96617, 0.24928),  # sphere 22
    (0.222963, 0.222963, 1.114815, 0.270533),  # sphere 23
    (0.891852, 0.334445, 0.037161, 0.315317),  # sphere 24
    (0.260124, 0.557408, 0.260124, 0.292602),  # sphere 25
    (-0.44593, -0.22296, 1.040494, 0.240828),  # sphere 26
    (-0.37161, -0.29728, -0.29728, 0.365989),  # sphere 27
    (0.445926, 0.371605, 0.74321, 0.350571),  # sphere 28
    (-0.33445, -0.40877, -1.26346, 0.213471),  # sphere 29
    (-0.59457, -0.63173, -0.33445, 0.200115),  # sphere 30
    (-0.22296, -0.22296, 0.037161, 0.430164),  # sphere 31
    (0.408766, 0.074321, -0.85469, 0.203536),  # sphere 32
    (0.631729, 0.148642, -0.70605, 0.24928),  # sphere 33
    (0.222963, 0.520247, -0.03716, 0.260124),  # sphere 34
    (-0.26012, 0.260124, -0.33445, 0.24928),  # sphere 35
    (-0.59457, -0.33445, 0.780371, 0.246495),  # sphere 36
    (-0.48309, -0.59457, -0.92901, 0.161979),  # sphere 37
    (0.0, 0.408766, 0.817531, 0.315317),  # sphere 38
    (0.260124, 0.074321, 0.445926, 0.48877),  # sphere 39
)

# Tables 7.5 and 7.6: 2D clumps at 98 % area coverage, discs as (x, y, r), stored as (x, y, 0, r). The tables' text
# was recovered from a scanned print; rows whose digits did not survive are left out, and each omission is noted.
# Table 7.5 "ODEC Data (2-D) for Daytona Beach Sand Grains (98% Area Coverage)".
_TABLE_7_5 = {
    # particle 1: disc 11 is left out: its X reads "043900" (sign and decimal point lost); Y 0.485585, r 0.632335.
    1: ((0.044911, 0.071133, 0.837580), (-0.11790, -0.476535, 0.666082), (-0.029098, 0.603999, 0.554822),
        (0.163326, -0.713364, 0.384278), (-0.029098, 0.367170, 0.710642), (-0.014296, 0.826027, 0.397726),
        (0.533372, -0.121291, 0.380554), (0.548174, 0.248755, 0.370046), (-0.088305, -0.269309, 0.740092),
        (0.000506, 0.011926, 0.828109)),
    2: ((-0.042798, 0.049540, 0.765721), (0.005206, -0.366491, 0.744529), (-0.026796, 0.417568, 0.734140),
        (0.389235, -0.638512, 0.416031), (0.181219, 0.737592, 0.448034), (-0.154806, -0.622511, 0.519238),
        (-0.202810, 0.561578, 0.534066), (0.213222, -0.510502, 0.576043)),
    3: ((0.086271, 0.140719, 0.781997), (-0.632913, -0.379744, 0.511787), (0.777067, 0.055552, 0.461458),
        (-0.244932, -0.162096, 0.649161), (-0.793783, -0.493299, 0.420223), (-0.074599, 0.689570, 0.336966),
        (0.341771, 0.140719, 0.674795), (1.051492, 0.197496, 0.243292), (0.956863, -0.143170, 0.243292),
        (-0.093525, -0.020152, 0.719433), (-0.973579, -0.682558, 0.199621)),
    # particle 4 is left out: rows 9 to 14 of its 14 discs are misaligned and their digits garbled in the print.
}
# Table 7.6 "ODEC Data (2-D) for Michigan Dune Sand Grains (98% Area Coverage)": all four particles are legible.
_TABLE_7_6 = {
    1: ((0.069201, 0.134643, 0.805323), (-0.189597, -0.522703, 0.623633), (0.131312, 0.357210, 0.778547),
        (-0.329348, -0.926428, 0.331019), (-0.163717, -0.326017, 0.705470), (0.457398, 0.403793, 0.492369),
        (-0.065374, -0.118979, 0.748154), (0.012265, 0.538368, 0.580169)),
    2: ((-0.111929, -0.006224, 0.846130), (0.227153, 0.117078, 0.798189), (-0.370865, -0.345307, 0.625967),
        (0.498419, 0.283537, 0.565885), (-0.611306, -0.499436, 0.411543), (0.603227, -0.148023, 0.409878),
        (0.264144, 0.708932, 0.265960), (-0.438682, 0.437666, 0.344642), (-0.284553, -0.332977, 0.642625),
        (0.036034, 0.055427, 0.838187), (0.812842, 0.394510, 0.270846), (-0.216737, 0.006106, 0.754115)),
    3: ((0.062274, 0.366943, 0.747018), (-0.075913, -0.349117, 0.662960), (-0.031944, -1.096583, 0.319109),
        (0.062274, 0.775223, 0.506954), (-0.057069, -0.079024, 0.720619), (-0.069632, -0.694585, 0.497448),
        (0.018306, -1.291302, 0.212543), (0.074837, 0.429756, 0.737771), (0.018306, 0.247600, 0.745458),
        (0.049712, 0.530255, 0.679564)),
    4: ((0.259312, -0.047216, 0.708469), (-0.789453, 0.098815, 0.498936), (0.591200, -0.080404, 0.652664),
        (-0.278346, 0.098815, 0.638468), (-0.988585, 0.085539, 0.449215), (1.049205, -0.491945, 0.209589),
        (0.033629, 0.025800, 0.697090), (0.777057, -0.219797, 0.493386), (0.982827, 0.112090, 0.267576),
        (-0.497392, 0.112090, 0.577332)),
}


def _discs(rows):
    return tuple((x, y, 0.0, r) for x, y, r in rows)


BUILTIN_CLUMPS = {
    "michigan-dune-3d-1": BuiltinClump(
        "michigan-dune-3d-1", "Michigan Dune", 3, 0.85, "Das, table 7.7, particle 1", _TABLE_7_7
    ),
    "daytona-beach-3d-1": BuiltinClump(
        "daytona-beach-3d-1", "Daytona Beach", 3, 0.85, "Das, table 7.8, particle 1", _TABLE_7_8
    ),
    **{f"daytona-beach-2d-{k}": BuiltinClump(
        f"daytona-beach-2d-{k}", "Daytona Beach", 2, 0.98,
        f"Das, table 7.5, particle {k}" + (" (disc 11 illegible, left out)" if k == 1 else ""), _discs(rows))
       for k, rows in _TABLE_7_5.items()},
    **{f"michigan-dune-2d-{k}": BuiltinClump(
        f"michigan-dune-2d-{k}", "Michigan Dune", 2, 0.98, f"Das, table 7.6, particle {k}", _discs(rows))
       for k, rows in _TABLE_7_6.items()},
}


def builtin_clump(key):
    """One of the clumps the dissertation prints (tables 7.4-7.8), by key.

    Parameters
    ----------
    key : str
        One of `BUILTIN_CLUMPS` (``odec clumps`` lists them).

    Returns
    -------
    BuiltinClump
        Its spheres (x, y, z, r) as printed, material, dimension, coverage and source table.

    Raises
    ------
    InputError
        On an unknown key, listing the known ones.

    Examples
    --------
    >>> clump = builtin_clump("daytona-beach-3d-1")
    >>> clump.dimension, len(clump.radii), clump.source
    (3, 39, 'Das, table 7.8, particle 1')
    """
    try:
        return BUILTIN_CLUMPS[key]
    except KeyError:
        known = ", ".join(sorted(BUILTIN_CLUMPS))
        raise InputError(f"no built-in clump {key!r}; known: {known}") from None
