"""Grain size distributions as discrete size classes with mass fractions."""

from dataclasses import dataclass

import numpy as np
from statistics import NormalDist

from ..errors import InputError
from ..validation import positive_integer, positive_number


_NORMAL = NormalDist()  # the standard library's; scipy.stats alone takes 1.4 s to import here


@dataclass(frozen=True)
class Gradation:
    """Size classes (equivalent diameters, mm) and their mass fractions (summing to 1)."""

    sizes_mm: tuple
    mass_fractions: tuple

    def __post_init__(self):
        sizes = np.asarray(self.sizes_mm, dtype=float)
        fractions = np.asarray(self.mass_fractions, dtype=float)
        if sizes.ndim != 1 or sizes.size == 0 or sizes.shape != fractions.shape:
            raise InputError("gradation needs as many mass fractions as sizes, at least one")
        for s in sizes:
            positive_number("gradation size (mm)", s)
        for f in fractions:
            positive_number("gradation mass fraction", f)
        if abs(fractions.sum() - 1.0) > 1e-6:
            raise InputError(f"gradation mass fractions must sum to 1, got {fractions.sum():.6g}")

    @classmethod
    def from_sizes(cls, sizes_mm, mass_fractions):
        """Classes given directly; fractions are normalised to sum to 1."""
        fractions = np.asarray([positive_number("gradation mass fraction", f) for f in mass_fractions])
        return cls(tuple(float(s) for s in sizes_mm), tuple(float(f) for f in fractions / fractions.sum()))

    @classmethod
    def from_d50_cu(cls, d50_mm, cu, *, classes=5, span=1.5):
        """A log-normal (by mass) gradation with median ``d50_mm`` and uniformity ``cu = D60 / D10``.

        ``classes`` equal-width classes in log size cover ``span`` standard deviations either side of the median.
        ``cu = 1`` gives a single size.
        """
        d50 = positive_number("d50_mm", d50_mm)
        cu = positive_number("cu", cu)
        if cu < 1:
            raise InputError(f"cu (D60/D10) must be >= 1, got {cu!r}")
        classes = positive_integer("gradation classes", classes)
        if cu == 1 or classes == 1:
            return cls((d50,), (1.0,))
        s = np.log(cu) / (_NORMAL.inv_cdf(0.6) - _NORMAL.inv_cdf(0.1))
        edges = np.linspace(-span, span, classes + 1)
        fractions = np.diff([_NORMAL.cdf(float(e)) for e in edges])
        centres = 0.5 * (edges[1:] + edges[:-1])
        sizes = d50 * np.exp(s * centres)
        return cls(tuple(sizes.tolist()), tuple((fractions / fractions.sum()).tolist()))

    @property
    def d50_mm(self):
        """Mass-median size by log interpolation of the cumulative curve (mm)."""
        sizes = np.asarray(self.sizes_mm)
        order = np.argsort(sizes)
        cumulative = np.cumsum(np.asarray(self.mass_fractions)[order])
        return float(np.exp(np.interp(0.5, cumulative - 0.5 * np.asarray(self.mass_fractions)[order],
                                      np.log(sizes[order]))))

    def number_fractions(self, volume_per_size3):
        """Fractions by number of grains when a grain of size D has volume ``volume_per_size3 * D**3``."""
        sizes = np.asarray(self.sizes_mm)
        counts = np.asarray(self.mass_fractions) / (volume_per_size3 * sizes ** 3)
        return counts / counts.sum()
