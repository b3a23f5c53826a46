"""Virtual sand: new star-shaped grains whose spherical-harmonic degree spectrum matches a set of real ones.

Each real grain's ln r is expanded in its principal frame. Form (degrees 1-2: the ellipsoid the grain is closest
to) is drawn from a Gaussian per coefficient, signs kept, so flat sands stay flat; degrees 3 and up (angularity,
texture) get magnitudes from a log-normal per (n, m) and random phases; the size is one of the real grains'. Drawn
in ln r, every surface is star-shaped. The result is expanded in r to the model's degree like any grain file.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..validation import positive_integer
from ..geometry.harmonics import format_anm, sh_radius, voxelize_sh
from ..geometry.spherical import fit_function, reconstruction_mesh, to_spherical
from ..atomic import write_text_atomic


def degree_spectrum(coefficients, degree=None):
    """The degree spectrum E_n = sum_m |a_nm|^2 / |a_00|^2 of a spherical-harmonic expansion, n = 0 .. degree.

    Parameters
    ----------
    coefficients : dict
        {(n, m): complex}, -n <= m <= n.
    degree : int, optional
        The highest degree; the expansion's own when omitted.

    Returns
    -------
    (degree + 1,) ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from odec.examples import example_grain_path
    >>> from odec.geometry.harmonics import read_anm
    >>> np.round(degree_spectrum(read_anm(example_grain_path("ma106a-00002")), 4), 4).tolist()
    [1.0, 0.0079, 0.1343, 0.0012, 0.0252]
    """
    top = max(n for n, _ in coefficients) if degree is None else int(degree)
    energy = np.zeros(top + 1)
    for (n, _), a in coefficients.items():
        if n <= top:
            energy[n] += abs(a) ** 2
    if energy[0] <= 0:
        raise InputError("the expansion has a_00 = 0: no mean radius")
    return energy / energy[0]


#: Degrees drawn jointly (mean and covariance of the real grains', in the principal frame): the form.
FORM_DEGREE = 4
#: The form coefficients (m >= 0; m = 0 ones are real).
FORM_PARTS = tuple((n, m) for n in range(1, FORM_DEGREE + 1) for m in range(n + 1))


def _parts(value, key):
    return (value.real,) if key[1] == 0 else (value.real, value.imag)


def _directions():
    import trimesh


    directions = np.asarray(trimesh.creation.icosphere(subdivisions=5).vertices)  # 10242, nearly uniform
    _, theta, phi = to_spherical(directions)
    return directions, theta, phi


def principal_frame_log_coefficients(coefficients, degree):
    """Expansion of ln r of a grain turned so that its principal axes of inertia (longest first) lie along x, y, z.

    The axes are taken about the expansion centre, which keeps the surface star-shaped about it.

    Parameters
    ----------
    coefficients : dict
        The grain's expansion of r, {(n, m): complex}.
    degree : int
        Degree of the ln r expansion.

    Returns
    -------
    dict
        {(n, m): complex} of ln r for n <= ``degree``, negative m included.

    Examples
    --------
    >>> from odec.examples import example_grain_path
    >>> from odec.geometry.harmonics import read_anm
    >>> frame = principal_frame_log_coefficients(read_anm(example_grain_path("ma106a-00002")), 4)
    >>> len(frame), f"{frame[(0, 0)].real:.3f}"
    (25, '-1.541')
    """

    directions, theta, phi = _directions()
    r = sh_radius(coefficients, theta, phi)
    if np.any(r <= 0):
        raise InputError("the expansion has r <= 0 somewhere: not a star-shaped grain")
    volume = np.sum(r ** 3) / 3  # per unit solid-angle cell; the common factor cancels
    centroid = np.sum((r ** 4 / 4)[:, None] * directions, axis=0) / volume
    second = np.einsum("p,pi,pj->ij", r ** 5 / 5, directions, directions) - volume * np.outer(centroid, centroid)
    values, vectors = np.linalg.eigh(second)
    axes = vectors[:, np.argsort(values)[::-1]].T
    if np.linalg.det(axes) < 0:
        axes[2] *= -1
    _, theta_p, phi_p = to_spherical(directions @ axes.T)
    return fit_function(np.log(r), theta_p, phi_p, int(degree))


@dataclass(frozen=True)
class ShapeModel:
    """Statistics of real grains' ln r expansions in their principal frames.

    Modelling ln r rather than r keeps every drawn surface star-shaped (r = exp(...) > 0), and makes roughness
    scale with the local radius, as on real grains. ``form``: (mean, std) of the real and imaginary parts of the
    coefficients of degrees 1-2 as one vector (mean and covariance: the ellipsoid a grain is closest to, signs and
    correlations kept so flat sands stay flat);
    ``texture``: (mean, std) of ln |b_nm|^2 for degrees >= 3 (drawn with random phases); ``log_mean_radius``:
    b_00 of each real grain. ``spectrum_mean`` and ``spectrum_std``: the real grains' degree spectra of r.
    """

    degree: int
    form: dict
    texture: dict
    log_mean_radius: np.ndarray
    spectrum_mean: np.ndarray
    spectrum_std: np.ndarray
    grains: int

    @classmethod
    def from_coefficients(cls, sets, *, degree=20):
        """The shape model of a set of real grains.

        Parameters
        ----------
        sets : iterable of dict
            Each grain's expansion of r, {(n, m): complex}; at least 2.
        degree : int, optional
            Highest degree modelled (at most the lowest degree of the sets).

        Returns
        -------
        ShapeModel

        Raises
        ------
        InputError
            For fewer than 2 grains.
        """
        sets = list(sets)
        if len(sets) < 2:
            raise InputError(f"a shape model needs at least 2 real grains, got {len(sets)}")
        top = min(int(degree), min(max(n for n, _ in c) for c in sets))
        frames = [principal_frame_log_coefficients(c, top) for c in sets]
        texture = {}
        for n in range(FORM_DEGREE + 1, top + 1):
            for m in range(n + 1):
                values = np.array([f[(n, m)] for f in frames])
                log_energy = np.log(np.maximum(np.abs(values) ** 2, 1e-300))
                texture[(n, m)] = (float(log_energy.mean()), float(log_energy.std(ddof=1)))
        vectors = np.array([[part for key in FORM_PARTS for part in _parts(f[key], key)] for f in frames])
        form = (vectors.mean(axis=0), np.cov(vectors.T))
        spectra = np.array([degree_spectrum(c, top) for c in sets])
        return cls(top, form, texture, np.array([f[(0, 0)].real for f in frames]), spectra.mean(axis=0),
                   spectra.std(axis=0, ddof=1), len(sets))

    def draw(self, rng):
        """One random grain: its expansion of r, to degree ``self.degree``.

        Parameters
        ----------
        rng : numpy.random.Generator

        Returns
        -------
        dict
            {(n, m): complex}.
        """

        log_coefficients = {(0, 0): complex(rng.choice(self.log_mean_radius))}
        parts = iter(rng.multivariate_normal(*self.form, check_valid="ignore"))
        for n, m in FORM_PARTS:
            log_coefficients[(n, m)] = complex(next(parts), 0.0 if m == 0 else next(parts))
        for (n, m), (mean, std) in self.texture.items():
            magnitude = np.sqrt(np.exp(rng.normal(mean, std)))
            phase = rng.choice((0.0, np.pi)) if m == 0 else rng.uniform(0, 2 * np.pi)
            log_coefficients[(n, m)] = magnitude * np.exp(1j * phase)
        for (n, m), value in list(log_coefficients.items()):
            if m > 0:
                log_coefficients[(n, -m)] = (-1) ** m * np.conj(value)
        _, theta, phi = _directions()
        radius = np.exp(sh_radius(log_coefficients, theta, phi))
        return fit_function(radius, theta, phi, self.degree)


def virtual_grains(model, count, *, seed=0):
    """``count`` grains drawn from a `ShapeModel` (seeded, reproducible).

    Parameters
    ----------
    model : ShapeModel
    count : int
    seed : int, optional

    Returns
    -------
    list of dict
        One expansion of r per grain, {(n, m): complex} to the model's degree.

    Examples
    --------
    >>> from odec.examples import example_grain_names, example_grain_path
    >>> from odec.geometry.harmonics import read_anm
    >>> model = ShapeModel.from_coefficients([read_anm(example_grain_path(name)) for name in example_grain_names()],
    ...                                      degree=10)
    >>> grains = virtual_grains(model, 3, seed=1)
    >>> len(grains), len(grains[0]), grains[0] == virtual_grains(model, 3, seed=1)[0]
    (3, 121, True)
    """
    n = positive_integer("number of virtual grains", count)
    rng = np.random.default_rng(seed)
    return [model.draw(rng) for _ in range(n)]


def write_virtual_grains(grains, out_dir, *, voxels_across=64, size_mm=None, prefix="virtual"):
    """Write each grain as ``.dat`` coefficients, an ``.stl`` mesh and an ``.npy`` voxel mask.

    Parameters
    ----------
    grains : iterable of dict
        Expansions of r (`virtual_grains`).
    out_dir : str or path
        Created if missing.
    voxels_across : int, optional
        Voxels across the equivalent diameter of each mask.
    size_mm : float, optional
        Rescale every grain to that equivalent diameter (the files are then in mm).
    prefix : str, optional
        File names are ``PREFIX-0001.*``, ...

    Returns
    -------
    list of path
        The written files' common stem, one per grain.

    Examples
    --------
    >>> import tempfile
    >>> from odec.examples import example_grain_path
    >>> from odec.geometry.harmonics import read_anm
    >>> stems = write_virtual_grains([read_anm(example_grain_path("ma106a-00002"))], tempfile.mkdtemp(),
    ...                              voxels_across=24, size_mm=0.4)
    >>> sorted(path.name for path in stems[0].parent.iterdir())
    ['virtual-0001.dat', 'virtual-0001.npy', 'virtual-0001.stl']
    """
    import trimesh

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for k, coefficients in enumerate(grains, start=1):
        stem = out / f"{prefix}-{k:04d}"
        mask, h = voxelize_sh(coefficients, voxels_across=positive_integer("voxels across", voxels_across))
        if size_mm is not None:
            factor = float(size_mm) / (h * voxels_across)
            coefficients = {key: value * factor for key, value in coefficients.items()}
        write_text_atomic(stem.with_suffix(".dat"), format_anm(coefficients))
        vertices, faces = reconstruction_mesh(coefficients)
        partial = stem.with_name(f".{stem.name}.tmp.stl")
        trimesh.Trimesh(vertices, faces, process=False).export(partial)
        partial.replace(stem.with_suffix(".stl"))
        partial = stem.with_name(f".{stem.name}.tmp.npy")
        np.save(partial, mask)
        partial.replace(stem.with_suffix(".npy"))
        written.append(stem)
    return written
