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
    """A clump as printed: ``spheres`` rows are ``(x, y, z, r)``."""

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

BUILTIN_CLUMPS = {
    "michigan-dune-3d-1": BuiltinClump(
        "michigan-dune-3d-1", "Michigan Dune", 3, 0.85, "Das, table 7.7, particle 1", _TABLE_7_7
    ),
    "daytona-beach-3d-1": BuiltinClump(
        "daytona-beach-3d-1", "Daytona Beach", 3, 0.85, "Das, table 7.8, particle 1", _TABLE_7_8
    ),
}


def builtin_clump(key):
    """Return the built-in clump ``key`` (one of ``BUILTIN_CLUMPS``)."""
    try:
        return BUILTIN_CLUMPS[key]
    except KeyError:
        known = ", ".join(sorted(BUILTIN_CLUMPS))
        raise InputError(f"no built-in clump {key!r}; known: {known}") from None
