"""Clumps of overlapping spheres: file formats, the dissertation's printed clumps, mass properties."""

from .builtin import builtin_clump, BUILTIN_CLUMPS
from .io import read_multisphere, write_multisphere
from .mass import MassProperties, union_mass_properties

__all__ = [
    "builtin_clump",
    "BUILTIN_CLUMPS",
    "read_multisphere",
    "write_multisphere",
    "MassProperties",
    "union_mass_properties",
]
