"""ODEC: cover a grain mask with overlapping inscribed discs (2D) or spheres (3D), biggest uncovered gain first.

Each candidate centre p carries its inscribed radius r_p (the Euclidean distance transform), so its disc or sphere
lies inside the grain. Greedy: add the candidate that covers the most still-uncovered grain points, until the
coverage target, the sphere budget, or a minimum gain. Coverage gain is submodular (a candidate's gain can only
shrink as others are added), so the lazy priority queue of Minoux picks exactly the candidates the naive greedy picks
(ties to the lowest candidate index in both), at a fraction of the cost.

Grain points are the centres of the mask's pixels/voxels; a point is covered when it lies strictly inside a sphere.
The inscribed radius is the distance to the nearest background point, so a sphere's points are all grain points;
squared distances are compared with r^2 - 1e-9 because r = sqrt(k) squared is not always k in floating point.
"""

import heapq
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..validation import positive_integer
from ..geometry.distance import check_grain_mask, inscribed_radius
from .skeleton import library_skeleton, maximal_ball_centres


@dataclass
class ClumpResult:
    """Spheres chosen for one grain, in voxel units of the input (origin: centre of voxel [0, 0, 0])."""

    centres_vox: np.ndarray
    radii_vox: np.ndarray
    coverage_curve: np.ndarray
    grain_points: int
    target: float
    reached_target: bool
    stop_reason: str
    seconds: float
    candidates: int
    gain_evaluations: int
    extra: dict = field(default_factory=dict)

    @property
    def n_spheres(self):
        return int(len(self.radii_vox))

    @property
    def coverage(self):
        return float(self.coverage_curve[-1]) if len(self.coverage_curve) else 0.0


class _Balls:
    """Lattice balls, cached: exact point counts by radius, and boolean ball masks by (half-width, radius)."""

    def __init__(self, ndim, max_radius):
        self.ndim = ndim
        k = int(math.ceil(max_radius)) + 1
        axis = np.arange(-k, k + 1)
        grids = np.meshgrid(*([axis] * ndim), indexing="ij")
        self.sorted_d2 = np.sort(sum(g.astype(np.int64) ** 2 for g in grids).ravel())
        self._d2 = {}
        self._masks = {}
        self._cached_bytes = 0

    def count(self, radius):
        """Number of lattice points strictly within ``radius`` of a lattice point (arrays of radii too)."""
        return np.searchsorted(self.sorted_d2, _r2(np.asarray(radius, dtype=float)), side="left")

    def d2(self, half):
        if half not in self._d2:
            axis = np.arange(-half, half + 1)
            grids = np.meshgrid(*([axis] * self.ndim), indexing="ij")
            self._d2[half] = sum(g.astype(np.int64) ** 2 for g in grids)
        return self._d2[half]

    CACHE_BYTES = 64 * 2 ** 20  # ball masks kept at most (a 256^3 grain has thousands of distinct radii)

    def mask(self, half, radius):
        """Lattice points strictly within ``radius`` of the centre of a (2 half + 1)^ndim box."""
        key = (half, radius)
        found = self._masks.get(key)
        if found is None:
            found = self.d2(half) < _r2(radius)
            if self._cached_bytes + found.nbytes > self.CACHE_BYTES:
                self._masks.clear()
                self._cached_bytes = 0
            self._masks[key] = found
            self._cached_bytes += found.nbytes
        return found


def _r2(radius):
    return radius * radius - 1e-9


def _ball_slices(centre, radius, shape):
    half = int(math.ceil(radius))
    lo = [c - half for c in centre]
    hi = [c + half + 1 for c in centre]
    inner = tuple(slice(max(l, 0), min(h, n)) for l, h, n in zip(lo, hi, shape))
    local = tuple(slice(s.start - l, s.stop - l) for s, l in zip(inner, lo))
    return half, inner, local


def _cover(uncovered, balls, centre, radius):
    half, inner, local = _ball_slices(centre, radius, uncovered.shape)
    uncovered[inner] &= ~balls.mask(half, radius)[local]


def clump_candidates(mask, *, method="maximal-balls", min_radius=1.0, radius=None):
    """Candidate sphere centres of a grain and their inscribed radii.

    Parameters
    ----------
    mask : bool ndarray
        One grain, 2D or 3D.
    method : {"maximal-balls", "skeleton", "all"}, optional
        Centres of maximal inscribed balls (default), the scikit-image medial axis / skeleton, or every grain point.
    min_radius : float, optional
        Candidates below this radius (pixels/voxels) are dropped.
    radius : ndarray, optional
        The mask's inscribed-radius field (`odec.geometry.distance.inscribed_radius`), when already computed.

    Returns
    -------
    points : (n, ndim) int ndarray
        Index coordinates of the candidates.
    radii : (n,) ndarray
        Their inscribed radii (pixels/voxels).

    Raises
    ------
    InputError
        On an unknown ``method``.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[:60, :90]
    >>> grain = ((xx - 45) / 35) ** 2 + ((yy - 30) / 20) ** 2 <= 1  # an ellipse, 70 x 40 pixels
    >>> points, radii = clump_candidates(grain)
    >>> points.shape[1], round(float(radii.max()), 1)
    (2, 20.0)
    """
    radius = inscribed_radius(mask) if radius is None else radius
    if method == "maximal-balls":
        where = maximal_ball_centres(mask, radius)
    elif method == "skeleton":
        where = library_skeleton(mask)
    elif method == "all":
        where = mask
    else:
        raise InputError(f"candidate method must be 'maximal-balls', 'skeleton' or 'all', got {method!r}")
    where = where & (radius >= min_radius)
    points = np.argwhere(where)
    return points, radius[tuple(points.T)]


def _check_target(coverage, max_spheres, min_gain_fraction):
    try:
        coverage = float(coverage)
    except (TypeError, ValueError):
        raise InputError(f"coverage target must be a number in (0, 1], got {coverage!r}") from None
    if not (0.0 < coverage <= 1.0):
        raise InputError(f"coverage target must lie in (0, 1], got {coverage!r}")
    if max_spheres is not None:
        max_spheres = positive_integer("max_spheres (sphere budget)", max_spheres)
    if not (0.0 <= float(min_gain_fraction) < 1.0):
        raise InputError(f"min_gain_fraction must lie in [0, 1), got {min_gain_fraction!r}")
    return coverage, max_spheres


@dataclass
class _State:
    """The greedy's progress, shared across candidate stages."""

    uncovered: np.ndarray
    n_points: int
    goal: int
    max_spheres: int | None
    min_gain: int
    covered: int = 0
    evaluations: int = 0
    centres: list = field(default_factory=list)
    radii: list = field(default_factory=list)
    curve: list = field(default_factory=list)


def _greedy(points, radii, balls, state, method, bounds=None):
    """Add spheres from one candidate set until a stop; return the reason.

    Lazy: a heap of upper bounds on each candidate's gain (``bounds``, default the lattice count of its ball, exact
    while nothing is covered); the top is re-evaluated and taken when its exact gain still beats every other bound
    (ties: lowest index, as the naive).
    """
    slices = {}

    def gain_of(i):
        if i not in slices:
            slices[i] = _ball_slices(tuple(points[i]), radii[i], state.uncovered.shape)
        half, inner, local = slices[i]
        return int(np.count_nonzero(state.uncovered[inner] & balls.mask(half, radii[i])[local]))

    if method == "lazy":
        bounds = balls.count(radii) if bounds is None else bounds
        heap = list(zip((-np.asarray(bounds)).tolist(), range(len(radii))))
        heapq.heapify(heap)
    while state.covered < state.goal:
        if state.max_spheres is not None and len(state.radii) >= state.max_spheres:
            return "sphere budget reached"
        if method == "lazy":
            best = None
            while heap:
                _, i = heapq.heappop(heap)
                gain = gain_of(i)
                state.evaluations += 1
                if not heap or (-gain, i) <= heap[0]:
                    best = (gain, i)
                    break
                heapq.heappush(heap, (-gain, i))
            if best is None:
                return "candidates exhausted"
            gain, i = best
        else:
            gains = np.array([gain_of(k) for k in range(len(radii))])
            state.evaluations += len(gains)
            i = int(np.argmax(gains))  # lowest index among ties
            gain = int(gains[i])
        if gain == 0:
            return "candidates exhausted"
        if gain < state.min_gain:
            return "no candidate adds the minimum gain"
        _cover(state.uncovered, balls, tuple(points[i]), radii[i])
        state.covered += gain
        state.centres.append(points[i])
        state.radii.append(radii[i])
        state.curve.append(state.covered / state.n_points)
    return "target reached"


def odec_clump(mask, *, coverage=0.95, max_spheres=None, min_radius_ratio=0.0, min_gain_fraction=0.0,
               candidates="maximal-balls", method="lazy", protrusion=0.0):
    """Cover a grain greedily with inscribed discs (2D) or spheres (3D), the biggest uncovered coverage first.

    Parameters
    ----------
    mask : bool ndarray
        One grain, 2D or 3D, not touching the border.
    coverage : float, optional
        Stop once this fraction of the grain's points is covered (in (0, 1]).
    max_spheres : int, optional
        Sphere budget; the best clump within it is returned and says it missed the target.
    min_radius_ratio : float, optional
        Drop candidates whose radius is below this fraction of the grain's equivalent radius (tiny spheres shrink
        the DEM time step).
    min_gain_fraction : float, optional
        Stop when the best candidate would add less than this fraction of the grain's points.
    candidates : {"maximal-balls", "skeleton", "all"}, optional
        Where sphere centres may go. When a thin set's gains are exhausted before the target, the greedy goes on
        over every grain point (``extra["candidate_stages"] == 2``).
    method : {"lazy", "naive"}, optional
        Lazy priority queue (default) or the naive greedy that re-evaluates every candidate each step.
    protrusion : float, optional
        Pixels/voxels added to every inscribed radius (default 0: spheres stay inside the grain). Larger spheres
        reach further for the same coverage, with fewer spheres and more excess outside the grain.

    Returns
    -------
    ClumpResult
        Centres and radii in the mask's pixel/voxel units, the coverage after each sphere, whether the target was
        reached and why the greedy stopped.

    Raises
    ------
    InputError
        On a bad mask (`odec.geometry.distance.check_grain_mask`), target, method or protrusion.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[:60, :90]
    >>> grain = ((xx - 45) / 35) ** 2 + ((yy - 30) / 20) ** 2 <= 1  # an ellipse, 70 x 40 pixels
    >>> clump = odec_clump(grain, coverage=0.9)
    >>> clump.n_spheres, clump.reached_target, round(clump.coverage, 3), clump.stop_reason
    (3, True, 0.932, 'target reached')
    >>> odec_clump(grain, coverage=0.99, max_spheres=3).stop_reason
    'sphere budget reached'
    """
    check_grain_mask(mask)
    coverage, max_spheres = _check_target(coverage, max_spheres, min_gain_fraction)
    if method not in ("lazy", "naive"):
        raise InputError(f"method must be 'lazy' or 'naive', got {method!r}")
    protrusion = float(protrusion)
    if not (0.0 <= protrusion <= 10.0):
        raise InputError(f"protrusion must lie in [0, 10] voxels, got {protrusion!r}")
    started = time.perf_counter()
    radius_field = inscribed_radius(mask)
    n_points = int(mask.sum())
    r_eq = (n_points / math.pi) ** 0.5 if mask.ndim == 2 else (3.0 * n_points / (4.0 * math.pi)) ** (1.0 / 3.0)
    min_radius = max(1.0, float(min_radius_ratio) * r_eq)
    # Boundary points (r < 2) all pass the maximal-ball test; left in the thin set they are taken one point at a time
    # before the fallback to every grain point can offer bigger gains off the ridge.
    first_radius = min_radius if candidates == "all" else max(min_radius, 2.0)
    points, radii = clump_candidates(mask, method=candidates, min_radius=first_radius, radius=radius_field)
    radii = radii + protrusion
    if len(points) == 0:
        raise InputError(f"no candidate sphere of radius >= {min_radius:.3g} voxels; lower min_radius_ratio "
                         f"or use a finer voxel size")
    balls = _Balls(mask.ndim, float(radius_field.max()) + protrusion)
    state = _State(uncovered=mask.copy(), n_points=n_points, goal=math.ceil(coverage * n_points - 1e-9),
                   max_spheres=max_spheres, min_gain=max(1, int(math.ceil(min_gain_fraction * n_points))))
    reason = _greedy(points, radii, balls, state, method)
    stages = 1
    if reason == "candidates exhausted" and candidates != "all":
        # the thin candidate set cannot reach into every corner: finish over every grain point
        points_all, radii_all = clump_candidates(mask, method="all", min_radius=min_radius, radius=radius_field)
        radii_all = radii_all + protrusion
        # Every lattice point closer to p than the nearest uncovered point is covered, so
        # gain(p) <= count(r_p) - count(min(d_uncovered(p), r_p)); candidates bounded by 0 are dropped.
        d_uncovered = inscribed_radius(~state.uncovered)[tuple(points_all.T)]
        bound = balls.count(radii_all) - balls.count(np.minimum(d_uncovered, radii_all))
        keep = bound > 0
        reason = _greedy(points_all[keep], radii_all[keep], balls, state, method, bounds=bound[keep])
        stages = 2
    centres = np.array(state.centres, dtype=float).reshape(-1, mask.ndim)
    radii_chosen = np.array(state.radii, dtype=float)
    curve = np.array(state.curve)
    seconds = time.perf_counter() - started
    return ClumpResult(
        centres_vox=centres, radii_vox=radii_chosen, coverage_curve=curve, grain_points=n_points,
        target=coverage, reached_target=state.covered >= state.goal, stop_reason=reason, seconds=seconds,
        candidates=int(len(points)), gain_evaluations=state.evaluations,
        extra={"min_radius_vox": min_radius, "equivalent_radius_vox": r_eq, "candidate_stages": stages,
               "protrusion_vox": protrusion},
    )
