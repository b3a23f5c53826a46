"""Grain size distributions as discrete size classes with mass fractions."""

import math
from dataclasses import dataclass

import numpy as np
from statistics import NormalDist

from ..errors import InputError
from ..validation import positive_integer, positive_number


_NORMAL = NormalDist()  # the standard library's; scipy.stats alone takes 1.4 s to import here

# odec's gradation when none is given (the settings' default, campaigns' [gradation], odec shear's --d50-mm/--cu):
# the dissertation's mean size (0.375 mm) and a uniform sand
DEFAULT_D50_MM = 0.375
DEFAULT_CU = 1.5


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
        """A gradation given directly as size classes; the fractions are normalised to sum to 1.

        Parameters
        ----------
        sizes_mm : sequence of float
            Equivalent diameters (mm).
        mass_fractions : sequence of float
            Any positive weights.

        Returns
        -------
        Gradation

        Raises
        ------
        InputError
            For a size or fraction that is not a positive number, or mismatched lengths.

        Examples
        --------
        >>> Gradation.from_sizes([0.3, 0.45], [1, 3]).mass_fractions
        (0.25, 0.75)
        """
        fractions = np.asarray([positive_number("gradation mass fraction", f) for f in mass_fractions])
        return cls(tuple(float(s) for s in sizes_mm), tuple(float(f) for f in fractions / fractions.sum()))

    @classmethod
    def from_d50_cu(cls, d50_mm, cu, *, classes=5, span=1.5):
        """A log-normal (by mass) gradation with median ``d50_mm`` and uniformity ``cu = D60 / D10``.

        ``classes`` equal-width classes in log size cover ``span`` standard deviations either side of the median.
        ``cu = 1`` gives a single size.

        Parameters
        ----------
        d50_mm : float
            Median size (mm).
        cu : float
            Uniformity coefficient D60 / D10 (>= 1).
        classes : int, optional
        span : float, optional
            Standard deviations (of ln D) either side of the median.

        Returns
        -------
        Gradation

        Raises
        ------
        InputError
            For a size <= 0, cu < 1 or classes < 1.

        Examples
        --------
        >>> gradation = Gradation.from_d50_cu(0.375, 1.5)
        >>> [round(size, 3) for size in gradation.sizes_mm]
        [0.273, 0.32, 0.375, 0.439, 0.515]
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
        return self.passing_size_mm(0.5)

    def passing_size_mm(self, fraction):
        """The size (mm) that ``fraction`` of the mass is finer than.

        By log interpolation of the cumulative curve through the classes' mid-points (the smallest or largest class
        beyond them).

        Parameters
        ----------
        fraction : float
            In [0, 1]; 0.5 gives D50, 0.1 gives D10.

        Returns
        -------
        float

        Examples
        --------
        >>> round(Gradation.from_d50_cu(0.375, 1.5).passing_size_mm(0.5), 3)
        0.375
        """
        sizes = np.asarray(self.sizes_mm)
        order = np.argsort(sizes)
        cumulative = np.cumsum(np.asarray(self.mass_fractions)[order])
        return float(np.exp(np.interp(fraction, cumulative - 0.5 * np.asarray(self.mass_fractions)[order],
                                      np.log(sizes[order]))))

    @property
    def cu(self):
        """Uniformity coefficient D60 / D10 of the classes (1 for a single size)."""
        return self.passing_size_mm(0.6) / self.passing_size_mm(0.1)

    def number_fractions(self, volume_per_size3):
        """Fractions by number of grains when a grain of size D has volume ``volume_per_size3 * D**3``.

        Parameters
        ----------
        volume_per_size3 : float
            The grain shape's volume at unit size (pi / 6 for spheres).

        Returns
        -------
        ndarray
            Summing to 1, one per class.

        Examples
        --------
        >>> import math
        >>> Gradation.from_sizes([1.0, 2.0], [0.5, 0.5]).number_fractions(math.pi / 6).round(4).tolist()
        [0.8889, 0.1111]
        """
        sizes = np.asarray(self.sizes_mm)
        counts = np.asarray(self.mass_fractions) / (volume_per_size3 * sizes ** 3)
        return counts / counts.sum()


def gradation_statement(sample, d50_mm, cu):
    """One plain sentence on whether a test of a library ``sample`` uses the sample's own gradation or another one.

    Parameters
    ----------
    sample : mapping
        A library sample row, with ``name``, ``d50_mm`` (mm) and ``cu`` (None when not recorded).
    d50_mm : float
        Median size the test uses (mm).
    cu : float
        Uniformity coefficient D60 / D10 the test uses.

    Returns
    -------
    str

    Examples
    --------
    >>> gradation_statement({"name": "Daytona Beach", "d50_mm": 0.2, "cu": 1.5}, 0.5, 1.5)
    "the test does not use Daytona Beach's own gradation (D50 0.2 mm, Cu 1.5) but D50 0.5 mm, Cu 1.5: its clump shapes at those sizes"
    >>> gradation_statement({"name": "sand A", "d50_mm": None, "cu": None}, 0.5, 1.5)
    'sand A has no recorded gradation; the test uses D50 0.5 mm, Cu 1.5'
    """
    name, own_d50, own_cu = sample["name"], sample.get("d50_mm"), sample.get("cu")
    used = f"D50 {d50_mm:.4g} mm, Cu {cu:.3g}"
    if own_d50 is None or own_cu is None:
        return f"{name} has no recorded gradation; the test uses {used}"
    if math.isclose(own_d50, d50_mm, rel_tol=1e-3) and math.isclose(own_cu, cu, rel_tol=1e-3):
        return f"the test uses {name}'s own gradation ({used})"
    return (f"the test does not use {name}'s own gradation (D50 {own_d50:.4g} mm, Cu {own_cu:.3g}) but {used}: "
            f"its clump shapes at those sizes")
