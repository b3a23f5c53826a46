"""Sample statistics of grain shape (dissertation chapter 5): the optimum sample size and size-shape regressions.

- `sample_size`: n = (z_{alpha/2} sigma / E)^2 (equation 5.1).
- `sample_size_study`: the three criteria of chapter 5.2 evaluated as grains are added one by one: the margin
  of error E_n = z s_n / sqrt(n) settles below a threshold (0.04 for aspect ratio), its change per added grain stays
  within +/- 0.001, and E_n as a percent of the mean stays below 5 %. The required sample size is the largest of the
  three (Toyoura sand: 90, 70 and 50 give 90).
- `size_shape_regressions`: linear, logarithmic, 2nd-degree polynomial and exponential fits of a descriptor
  against grain size with R^2 (table 5.5) and the F-test p-value, and `size_shape_verdict` for a sample.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy import stats as sps

from .errors import InputError
from .validation import number_in_range, positive_number


def z_value(confidence):
    """Two-sided standard normal variate z_{alpha/2} of a confidence level.

    Parameters
    ----------
    confidence : float
        Confidence level, strictly between 0 and 1.

    Returns
    -------
    float
        z such that P(|Z| < z) = ``confidence`` for a standard normal Z.

    Examples
    --------
    >>> round(z_value(0.95), 3), round(z_value(0.99), 3)
    (1.96, 2.576)
    """
    level = number_in_range("confidence level", confidence, 0.0, 1.0)
    if not 0 < level < 1:
        raise InputError(f"confidence level must lie strictly between 0 and 1, got {confidence!r}")
    return float(sps.norm.ppf(0.5 + level / 2))


def sample_size(sigma, margin, *, confidence=0.95):
    """Grains needed so that the sample mean lies within ``margin`` of the population mean (equation 5.1):
    n = (z sigma / E)^2, rounded up.

    Parameters
    ----------
    sigma : float
        Standard deviation of the descriptor in the population (its own unit), >= 0.
    margin : float
        Margin of error E (the descriptor's unit), > 0.
    confidence : float, optional
        Confidence level (0.95: z = 1.96).

    Returns
    -------
    int
        Number of grains.

    Examples
    --------
    Aspect ratio of Toyoura sand, sigma 0.18, mean known to within 0.04:

    >>> sample_size(0.18, 0.04)
    78
    """
    s = positive_number("standard deviation", sigma, allow_zero=True)
    e = positive_number("margin of error", margin)
    return int(np.ceil((z_value(confidence) * s / e) ** 2))


def _finite_values(values, name):
    array = np.asarray(values, dtype=float).ravel()
    if array.size == 0:
        raise InputError(f"{name}: no values")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name} holds NaN or infinite values at positions "
                         f"{np.flatnonzero(~np.isfinite(array))[:5].tolist()}")
    return array


@dataclass(frozen=True)
class SampleSizeStudy:
    """Margin of error as grains are added, the sample size each criterion asks for, and the required size.

    ``curve`` columns: n, mean, std, error (E_n), change (E_n - E_{n-1}), error_pct (100 E_n / mean).
    A criterion that the sample never meets has size None, and then ``required`` is None: measure more grains.
    """

    descriptor: str
    confidence: float
    curve: "object" = field(repr=False)  # pandas DataFrame
    by_error: int | None
    by_change: int | None
    by_percent: int | None
    thresholds: dict

    @property
    def required(self):
        sizes = (self.by_error, self.by_change, self.by_percent)
        return None if any(s is None for s in sizes) else max(sizes)

    def summary(self):
        """One line: the sample size each of chapter 5's three criteria gives, and the verdict.

        Returns
        -------
        str
        """
        def show(n):
            return "not reached" if n is None else str(n)

        verdict = (f"{self.required} grains" if self.required is not None
                   else f"more than the {len(self.curve)} grains measured")
        return (f"{self.descriptor}: error <= {self.thresholds['error']:g}: {show(self.by_error)}; "
                f"|change| <= {self.thresholds['change']:g}: {show(self.by_change)}; "
                f"error <= {self.thresholds['percent']:g} % of mean: {show(self.by_percent)} -> {verdict}")


def _settled(ok, n):
    """Smallest n from which ``ok`` holds to the end (None if it does not hold at the last grain)."""
    if not ok[-1]:
        return None
    failing = np.flatnonzero(~ok)
    return int(n[failing[-1] + 1]) if failing.size else int(n[0])


def sample_size_study(values, *, descriptor="descriptor", confidence=0.95, error=0.04, change=0.001,
                      percent=5.0, start=3):
    """The chapter 5.2 criteria evaluated on the first n grains for n = ``start`` .. len(values).

    Each criterion's size is the n from which it holds for every larger sample measured.

    Parameters
    ----------
    values : (N,) array_like
        One descriptor (its own unit), in the order the grains were measured.
    descriptor : str, optional
        Its name, for messages and the summary.
    confidence : float, optional
        Confidence level of the margin of error.
    error : float, optional
        Threshold of the margin of error E_n = z s_n / sqrt(n), in the descriptor's unit (0.04 for aspect ratio).
    change : float, optional
        Threshold of |E_n - E_{n-1}| per added grain (the descriptor's unit).
    percent : float, optional
        Threshold of 100 E_n / mean_n (percent).
    start : int, optional
        First sample size evaluated.

    Returns
    -------
    SampleSizeStudy
        The curve of E_n and the size each criterion asks for; ``required`` is the largest, or None when a
        criterion is not met by the grains measured.

    Raises
    ------
    InputError
        On NaN or infinite values, or fewer than ``start + 1`` of them.

    Examples
    --------
    >>> import numpy as np
    >>> aspect_ratio = np.random.default_rng(1).normal(1.4, 0.15, 200)
    >>> study = sample_size_study(aspect_ratio, descriptor="aspect ratio")
    >>> study.by_error, study.by_change, study.by_percent, study.required
    (46, 44, 9, 46)
    """
    import pandas as pd

    x = _finite_values(values, descriptor)
    if x.size < start + 1:
        raise InputError(f"{descriptor}: {x.size} values; the sample-size study needs at least {start + 1}")
    z = z_value(confidence)
    e_threshold = positive_number("error threshold", error)
    c_threshold = positive_number("change threshold", change)
    p_threshold = positive_number("percent threshold", percent)
    n = np.arange(1, x.size + 1)
    csum = np.cumsum(x)
    mean = csum / n
    with np.errstate(invalid="ignore", divide="ignore"):
        var = (np.cumsum(x * x) - n * mean * mean) / (n - 1)
    std = np.sqrt(np.clip(var, 0.0, None))
    err = z * std / np.sqrt(n)
    chg = np.diff(err, prepend=np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        pct = 100.0 * err / np.abs(mean)
    keep = n >= start
    curve = pd.DataFrame({"n": n[keep], "mean": mean[keep], "std": std[keep], "error": err[keep],
                          "change": chg[keep], "error_pct": pct[keep]})
    nk = n[keep]
    return SampleSizeStudy(
        descriptor, float(confidence), curve,
        by_error=_settled(err[keep] <= e_threshold, nk),
        by_change=_settled(np.abs(chg[keep]) <= c_threshold, nk),
        by_percent=_settled(pct[keep] <= p_threshold, nk),
        thresholds={"error": e_threshold, "change": c_threshold, "percent": p_threshold},
    )


REGRESSIONS = ("linear", "logarithmic", "polynomial2", "exponential")


@dataclass(frozen=True)
class Regression:
    """One fit y = f(d): its name, coefficients (highest power first for polynomials), R^2 and F-test p-value."""

    model: str
    coefficients: tuple
    r2: float
    p_value: float
    note: str = ""


def _fit_r2(design_x, y, degree):
    coeffs = np.polyfit(design_x, y, degree)
    fitted = np.polyval(coeffs, design_x)
    ss_res = float(((y - fitted) ** 2).sum())
    ss_tot = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 0.0
    dof = y.size - degree - 1
    if dof > 0 and r2 < 1:
        f = (r2 / degree) / ((1 - r2) / dof)
        p = float(sps.f.sf(f, degree, dof))
    else:
        p = 0.0 if r2 >= 1 else float("nan")
    return tuple(float(c) for c in coeffs), float(r2), p


def size_shape_regressions(size, descriptor, *, name="descriptor"):
    """Linear, logarithmic, 2nd-degree polynomial and exponential regressions of ``descriptor`` on ``size``.

    R^2 as spreadsheet trend lines report it (table 5.5): the exponential y = a e^(b d) is fitted and scored on
    ln y (defined only when every y > 0), the logarithmic y = a + b ln d needs every d > 0.

    Parameters
    ----------
    size : (N,) array_like
        Grain sizes (mm, or any unit), at least 4, not all equal.
    descriptor : (N,) array_like
        The descriptor of each grain (its own unit).
    name : str, optional
        The descriptor's name, for messages.

    Returns
    -------
    list of Regression
        One per model, in the order above; a model that does not apply has r2 = nan and a note.

    Examples
    --------
    >>> fits = size_shape_regressions([0.2, 0.3, 0.4, 0.5, 0.6], [1.1, 1.3, 1.5, 1.7, 1.9])
    >>> [(fit.model, round(fit.r2, 3)) for fit in fits]
    [('linear', 1.0), ('logarithmic', 0.974), ('polynomial2', 1.0), ('exponential', 0.994)]
    """
    d = _finite_values(size, "grain size")
    y = _finite_values(descriptor, name)
    if d.size != y.size:
        raise InputError(f"{name}: {y.size} values against {d.size} grain sizes")
    if d.size < 4:
        raise InputError(f"{name}: {d.size} grains; regressions need at least 4")
    if np.ptp(d) == 0:
        raise InputError(f"{name}: every grain has the same size; no size-shape regression is possible")
    fits = []
    coeffs, r2, p = _fit_r2(d, y, 1)
    fits.append(Regression("linear", coeffs, r2, p))
    if np.all(d > 0):
        coeffs, r2, p = _fit_r2(np.log(d), y, 1)
        fits.append(Regression("logarithmic", coeffs, r2, p))
    else:
        fits.append(Regression("logarithmic", (), float("nan"), float("nan"), "needs every size > 0"))
    coeffs, r2, p = _fit_r2(d, y, 2)
    fits.append(Regression("polynomial2", coeffs, r2, p))
    if np.all(y > 0):
        (b, ln_a), r2, p = _fit_r2(d, np.log(y), 1)
        fits.append(Regression("exponential", (float(np.exp(ln_a)), b), r2, p, "y = a exp(b d); R^2 on ln y"))
    else:
        fits.append(Regression("exponential", (), float("nan"), float("nan"), "needs every value > 0"))
    return fits


def size_shape_verdict(table, *, size_column="equivalent_diameter_mm", descriptors=None, r2_threshold=0.1,
                       alpha=0.05):
    """Per descriptor: the four regressions on grain size and a plain verdict.

    "no relationship" when every R^2 is below ``r2_threshold`` (the dissertation's R^2 were all below 0.09);
    otherwise "relationship" when the best fit is also significant (p < ``alpha``), else "weak, not significant".

    Parameters
    ----------
    table : pandas.DataFrame
        Descriptor rows, one per grain, with ``size_column``.
    size_column : str, optional
        The grain-size column (mm).
    descriptors : list of str, optional
        The columns to regress; the four Fourier harmonics by default.
    r2_threshold, alpha : float, optional
        The verdict's thresholds.

    Returns
    -------
    pandas.DataFrame
        One row per descriptor and model: r2, p_value, coefficients, note, best, verdict.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> rng = np.random.default_rng(0)
    >>> table = pd.DataFrame({"equivalent_diameter_mm": rng.uniform(0.2, 0.6, 50),
    ...                       "elongation_h2": rng.normal(0.1, 0.02, 50)})
    >>> size_shape_verdict(table, descriptors=["elongation_h2"])["verdict"].iloc[0]
    'no relationship'
    """
    import pandas as pd

    if size_column not in table:
        raise InputError(f"no column {size_column!r} in the descriptor table")
    if descriptors is None:
        descriptors = ["circularity_h1", "elongation_h2", "triangularity_h3", "squareness_h4"]
    rows = []
    for column in descriptors:
        if column not in table:
            raise InputError(f"no column {column!r} in the descriptor table")
        fits = size_shape_regressions(table[size_column], table[column], name=column)
        scored = [f for f in fits if np.isfinite(f.r2)]
        best = max(scored, key=lambda f: f.r2)
        if best.r2 < r2_threshold:
            verdict = "no relationship"
        elif best.p_value < alpha:
            verdict = "relationship"
        else:
            verdict = "weak, not significant"
        for fit in fits:
            rows.append({"descriptor": column, "model": fit.model, "r2": fit.r2, "p_value": fit.p_value,
                         "coefficients": " ".join(f"{c:.6g}" for c in fit.coefficients), "note": fit.note,
                         "best": fit is best, "verdict": verdict})
    return pd.DataFrame(rows)



def mean_spread(values, *, confidence=0.95):
    """Mean, sample standard deviation and the half-width of the Student-t interval of the mean.

    Parameters
    ----------
    values : iterable of float
        Values (one unit); NaN and infinite ones are left out.
    confidence : float, optional
        Confidence level of the interval.

    Returns
    -------
    mean, sd, half_width : float
        In the unit of ``values``; sd and half_width are NaN for fewer than two values, all three for none.

    Examples
    --------
    Friction angles of three assemblies (degrees):

    >>> [round(x, 2) for x in mean_spread([24.6, 23.3, 23.7])]
    [23.87, 0.67, 1.65]
    """
    x = np.asarray([v for v in values if np.isfinite(v)], dtype=float)
    if x.size == 0:
        return float("nan"), float("nan"), float("nan")
    if x.size == 1:
        return float(x[0]), float("nan"), float("nan")
    sd = float(x.std(ddof=1))
    return float(x.mean()), sd, float(sps.t.ppf(0.5 + confidence / 2, x.size - 1) * sd / np.sqrt(x.size))
