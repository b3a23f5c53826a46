"""The LIGGGHTS run directory a shear test's settings make (an input set, written but not run), its derived
quantities (time step, shear velocity, heights) and its run key. The settings themselves are in ``settings.py``.

Every number that reaches a LIGGGHTS script passes through here as a float or int and is written by Python's own
formatting, so no configuration value can inject a LIGGGHTS command.
"""

import hashlib
import json
import math
from dataclasses import asdict, dataclass, replace
from importlib import resources
from pathlib import Path

import numpy as np

from .. import __version__
from ..clumps.io import format_multisphere
from ..clumps.shapes import GrainMixture, GrainShape, shape_record  # noqa: F401 (GrainShape, GrainMixture: importable here)
from ..errors import InputError
from ..liggghts import stl
from ..liggghts.seeds import liggghts_seeds
from .settings import ASTM_D3080_THICKNESS_RATIO, ASTM_D3080_WIDTH_PER_THICKNESS, ASTM_D3080_WIDTH_RATIO
from .settings import ShearSettings  # noqa: F401 (the settings, importable here)

# Servo: platen speed = vservo * g e / (1 + |g e|) for a relative force error e. g = 2 holds sigma within 1 % on
# Hertz samples; a linear (hooke/stiffness) sample rang at +-25 % with it, and holds its mean with 0.5.
SERVO_GAIN = {"hertz": 2.0, "hooke/stiffness": 0.5}
# Grain volume fraction in the insertion region. Random insertion of spheres (checked by their whole volume)
# jams near 0.38; clumps are checked sphere by sphere, so their bounding spheres may interpenetrate. Measured with
# 200 grains in a 2.6 mm box: the Daytona Beach clump inserted fully up to 0.45, the Michigan Dune clump up to 0.43
# (0.54 left 10 of 200 out). A region too small shows as fewer grains inserted, which fails the run.
FILL_VOLUME_FRACTION = {True: 0.3, False: 0.35}
# Quasi-2D: grain area fraction in the insertion region (a slab of the layer's mid-plane).
FILL_AREA_FRACTION = 0.3
# Quasi-2D: the frictionless front and back planes stand this many largest-sphere diameters apart.
LAYER_WIDTH_FACTOR = 1.1
# Quasi-2D: sphere centres are inserted in a slab this thick about the mid-plane (LIGGGHTS needs some thickness).
INSERTION_SLAB_M = 1e-5  # 4 um works in a long box; LIGGGHTS' Monte Carlo region volume failed in a 3 mm one
APPROACH_SPEED = 0.5  # m/s, platen approach onto the settled grains
# Neighbour skin as a fraction of D50: the settling stage moves grains at metres per second, and a skin much
# smaller than this rebuilds the lists every few steps (measured: 3x slower for the Daytona clump at 0.026).
SKIN_FRACTION = 0.1
PREP_GRAVITY = 200.0 * 9.81  # m/s2, only while the grains settle before the servo takes over
# Preparation to a target void ratio (density.in): the grains' friction is lowered in steps of this much from the
# preparation friction, each step followed by a consolidation under the servo, until the void ratio is at most the
# target plus DENSITY_STOP_MARGIN. A step of 0.025 lowers the void ratio of a sphere sample by about 0.005
# (docs/shear.md), well inside the 0.02 the test must end within.
DENSITY_FRICTION_STEP = 0.025
DENSITY_STOP_MARGIN = 0.005
# Shear until the peak has passed (shear_stop.in, when stop_after_peak): chunks of 1/STOP_CHUNKS of the shear path;
# a new maximum of the chunk-averaged shear stress counts when it is STOP_RISE above the last; the shear ends when
# the last counted maximum lies STOP_QUARTER of the path travelled behind, after at least STOP_MIN_FRACTION of the
# box length. The curve then passes odec's peak test (analysis.peak_state): its maximum lies more than 10 % of the
# path before the end and it has dropped, or flattened, since.
STOP_CHUNKS = 40
STOP_RISE = 0.01
STOP_QUARTER = 0.25
STOP_MIN_FRACTION = 0.1
# Settle until at rest (settle.in, when settle_until_rest): the fixed settle (1.5 free-fall times of the fill
# height) in SETTLE_CHUNKS chunks, the kinetic energy checked after each; the settle ends at the second check in a
# row below the consolidation's ke_tol.
SETTLE_CHUNKS = 20
# The consolidation criterion (consolidate.in) judges the platen force averaged over the last history interval when
# that interval is at least CRITERION_MIN_CHUNK_FRACTION of a consolidation chunk, and over as many history
# intervals as make one whole chunk when it is shorter. On a servoed platen the force can run a limit cycle whose
# period is the chunk itself (each `run` restarts the servo's motion): measured on 1600 spheres at 250 kPa and
# inertial number 4e-3 (history interval 25 steps, chunk 200), the 25-step means swung from 0.96 to 1.02 of the
# target with the chunk's period, the check always saw the same phase (2.2 % above the target, outside the 2 %
# tolerance) and 2 of 3 consolidations were reported as failed while the chunk's mean held the target within
# 0.3 %. With one-step intervals (a very short shear) the check saw single steps, 127-148 % off. The whole chunk
# is the sound window; the history interval is kept where it was measured to work, so that the committed
# validation keeps its inputs: every committed run whose interval was 0.195 of a chunk or more (up to 2.5
# chunks; 306 runs) consolidated steadily.
CRITERION_MIN_CHUNK_FRACTION = 0.19
# Generation by growth in place (grow.in, when generation_void_ratio): the grains are inserted at this fraction of
# their size (3D: a solid fraction of about 0.26 at e = 0.45; quasi-2D: 0.3 of the area at e = 0.3, as the settled
# insertion), below GROWTH_FILL of the lid's expected height, then grow linearly in diameter in GROWTH_CHUNKS runs
# (a diameter grows by at most 1/100 of its final size per run, well inside the neighbour skin of 0.1 D50) of as
# many steps in all as the settling would take, fix adapt acting every GROWTH_EVERY steps, and rest a quarter of
# that under the lid. The time step is the full-size grains'; the small grains of the start, for which it is a
# larger fraction of their Rayleigh time, barely touch (measured: 800 spheres at e = 0.45 and 416 discs at 0.30
# grew without a lost grain, docs/validation/generation/).
GROWTH_START_SCALE = {3: 0.7, 2: 0.6}
GROWTH_FILL = 0.9
GROWTH_CHUNKS = 40
GROWTH_EVERY = 10
# Shape conversion (convert.in, clumps with a generation void ratio): Das generated spheres at his void ratio and
# replaced each by a randomly oriented clump of the same size (the shape conversion of Ashmawy et al. 2003,
# dissertation chapters 2 and 7.3). Each grown sphere's clump is inserted with its centre of mass within
# CONVERSION_REGION_FRACTION of D50 of the sphere's centre. The overlaps then relax in a box of one-sided penalty
# walls (period 2 pi / CONVERSION_PENALTY_OMEGA_DT steps), under viscous damping (a clump's velocity decays over
# CONVERSION_DAMPING_STEPS of the test's steps), at CONVERSION_STEP_FRACTION of the test's time step: measured on 200
# Daytona clumps, the test's own step lost grains within 20 steps of the conversion, the clumps having up to 340
# overlapping sphere pairs each. The lid is then servoed down to the test's force.
CONVERSION_REGION_FRACTION = 1e-3
CONVERSION_PENALTY_OMEGA_DT = 0.2
CONVERSION_DAMPING_STEPS = (5.0, 50.0)  # the relaxation's, the unloading's
CONVERSION_STEP_FRACTION = 0.1
# steps (of the shorter time step) to relax the overlaps in the penalty box, and per chunk of the lid's unloading
# (at most CONVERSION_UNLOAD_CHUNKS chunks)
CONVERSION_STEPS = (3000, 500)
CONVERSION_UNLOAD_CHUNKS = 100


def rayleigh_time(radius_m, density, youngs_modulus_pa, poisson_ratio):
    """Rayleigh wave time of a sphere: pi r sqrt(rho / G) / (0.1631 nu + 0.8766), with G = E / (2 (1 + nu)).

    The usual time-step scale of Hertz contacts in DEM.

    Parameters
    ----------
    radius_m : float
        Sphere radius (m).
    density : float
        Solid density (kg/m3).
    youngs_modulus_pa : float
        Young's modulus (Pa).
    poisson_ratio : float

    Returns
    -------
    float
        The Rayleigh time (s).

    Examples
    --------
    >>> f"{rayleigh_time(1e-4, 2650.0, 1e8, 0.3):.3e}"
    '2.818e-06'
    """
    shear_modulus = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))
    return math.pi * radius_m * math.sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


@dataclass(frozen=True)
class DerivedQuantities:
    """Numbers computed from the settings and the shape; all SI. Written to run.json."""

    timestep_s: float
    smallest_subsphere_m: float
    shear_velocity_m_s: float
    estimated_height_m: float
    lower_height_m: float
    fill_height_m: float
    solid_volume_m3: float
    shear_steps: int
    history_every: int
    shear_timestep_s: float | None = None  # the shear's own time step (shear_timestep_fraction); None: timestep_s


def derive(settings, shape):
    """Time step, shear velocity (inertial number), shear steps and box heights of a test.

    The time step is ``timestep_fraction`` of the Rayleigh time of the smallest sub-sphere under Hertz contacts,
    and of `linear_critical_timestep` (from the grains' masses and inertia) under ``hooke/stiffness``. The shear
    velocity gives the settings' inertial number I = v d50 / (H sqrt(sigma / rho)) on the estimated sample height H.
    With ``shear_timestep_fraction``, ``timestep_s`` is the preparation's step and the shear's steps and history
    interval come from ``shear_timestep_s``.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture
        Normalised to unit equivalent diameter.

    Returns
    -------
    DerivedQuantities
        All SI (s, m, m/s, m3); written to the run's ``parameters.json``.

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> d = derive(ShearSettings(), GrainShape.sphere())
    >>> f"{d.timestep_s:.2e} s, {d.shear_velocity_m_s:.3f} m/s, {d.shear_steps} steps"
    '7.47e-07 s, 0.046 m/s, 46204 steps'
    """
    sizes = np.asarray(settings.gradation.sizes_mm) * 1e-3
    fractions = settings.gradation.number_fractions(shape.volume)
    mean_volume = float(np.sum(fractions * shape.volume * sizes ** 3))
    solid = settings.grains * mean_volume
    reach = 2.0 * shape.bounding_radius * settings.gradation.d50_mm * 1e-3
    if settings.dimension == 2:  # heights from the grains' area in the plane
        solid_area = settings.grains * float(np.sum(fractions * shape.area_unit * sizes ** 2))
        length = settings.box_length_mm * 1e-3
        estimated_height = solid_area / (0.78 * length)
        lower_height = 0.5 * solid_area / (0.82 * length)
        usable_length = max(length - reach, 0.2 * length)
        fill_height = solid_area / (FILL_AREA_FRACTION * usable_length) + reach
    else:
        area = settings.box_length_mm * settings.box_width_mm * 1e-6
        # Heights: the lower half is half of a dense (phi = 0.64) sample, so the shear plane stays in the sample.
        estimated_height = solid / (0.60 * area)
        lower_height = 0.5 * solid / (0.64 * area)
        # all_in: a grain's bounding sphere must fit inside the region, so the usable plan loses a bounding diameter
        usable = max(settings.box_length_mm * 1e-3 - reach, 0.2 * settings.box_length_mm * 1e-3) * max(
            settings.box_width_mm * 1e-3 - reach, 0.2 * settings.box_width_mm * 1e-3)
        fill_height = solid / (FILL_VOLUME_FRACTION[shape.is_sphere] * usable) + reach
    r_min = shape.smallest_radius * sizes.min()
    if settings.contact_model == "hertz":
        critical = rayleigh_time(r_min, settings.density, settings.youngs_modulus_pa, settings.poisson_ratio)
    else:
        critical = linear_critical_timestep(settings, shape)
    dt = settings.timestep_fraction * critical
    dt_shear = settings.shear_timestep_fraction * critical if settings.shears_at_another_timestep else None
    d50 = settings.gradation.d50_mm * 1e-3
    sigma = settings.sigma_kpa * 1e3
    # inertial number I = (v / H) d50 sqrt(rho / sigma)
    velocity = settings.inertial_number * estimated_height / (d50 * math.sqrt(settings.density / sigma))
    steps = int(math.ceil(settings.shear_mm * 1e-3 / (velocity * (dt_shear or dt))))
    every = max(1, steps // settings.history_rows)
    return DerivedQuantities(dt, r_min, velocity, estimated_height, lower_height, fill_height, solid, steps, every,
                             dt_shear)


def layer_width_m(settings, shape):
    """Distance (m) between the frictionless front and back planes of a quasi-2D test; the box width in 3D.

    In 2D it is `LAYER_WIDTH_FACTOR` times the largest sphere's diameter, so that the layer holds one grain.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture

    Returns
    -------
    float
        Width (m).

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> layer_width_m(ShearSettings(), GrainShape.sphere())
    0.004
    """
    if settings.dimension != 2:
        return settings.box_width_mm * 1e-3
    return LAYER_WIDTH_FACTOR * 2.0 * float(shape.radii.max()) * max(settings.gradation.sizes_mm) * 1e-3


@dataclass(frozen=True)
class SampleSize:
    """A sample's size against its largest grain (mm), and ASTM D3080's rule of thumb."""

    largest_grain_mm: float  # longest dimension of a grain of the largest size class
    width_mm: float  # the box's smaller plan dimension (3D) or its length (quasi-2D)
    height_mm: float  # estimated consolidated sample height

    @property
    def width_ratio(self):
        return self.width_mm / self.largest_grain_mm

    @property
    def height_ratio(self):
        return self.height_mm / self.largest_grain_mm

    @property
    def too_thick(self):
        """Whether the sample is less than twice as wide as it is high (ASTM D3080's width to thickness ratio)."""
        return self.width_mm < ASTM_D3080_WIDTH_PER_THICKNESS * self.height_mm

    @property
    def grain_ratios_met(self):
        """Whether the sample is at least 10 and 6 times its largest grain across and high (ASTM D3080)."""
        return self.width_ratio >= ASTM_D3080_WIDTH_RATIO and self.height_ratio >= ASTM_D3080_THICKNESS_RATIO

    @property
    def meets_astm_d3080(self):
        return self.grain_ratios_met and not self.too_thick

    def describe(self):
        """One line: the ratios, and what ASTM D3080 asks when they fall short.

        Returns
        -------
        str
        """
        text = (f"sample {self.width_mm:.3g} mm wide and about {self.height_mm:.2g} mm high, "
                f"{self.width_ratio:.1f} and {self.height_ratio:.1f} times its largest grain "
                f"({self.largest_grain_mm:.3g} mm long)")
        if self.too_thick:
            text += (f"; less than {ASTM_D3080_WIDTH_PER_THICKNESS:g} times as wide as high (ASTM D3080's width to "
                     "thickness ratio): the box's walls carry a larger share of the load")
        if self.meets_astm_d3080:
            return text + f"; meets ASTM D3080 (at least {ASTM_D3080_WIDTH_RATIO:g} and " \
                          f"{ASTM_D3080_THICKNESS_RATIO:g} times)"
        if self.grain_ratios_met:
            return text
        return text + f"; below ASTM D3080's {ASTM_D3080_WIDTH_RATIO:g} and {ASTM_D3080_THICKNESS_RATIO:g} " \
                      "times: the angle may depend on the sample size (see docs/validation/rev/)"


def sample_size(settings, shape):
    """The `SampleSize` of a test: its box and estimated height against the longest dimension of its largest grains.

    The largest grain is `GrainShape.longest_extent` times the largest size class.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture

    Returns
    -------
    SampleSize

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> size = sample_size(ShearSettings(), GrainShape.sphere())
    >>> f"{size.width_ratio:.1f} {size.height_ratio:.1f} {size.meets_astm_d3080}"
    '7.8 3.8 False'
    """
    largest = shape.longest_extent * max(settings.gradation.sizes_mm)
    width = settings.box_length_mm if settings.dimension == 2 else min(settings.box_length_mm, settings.box_width_mm)
    height = derive(settings, shape).estimated_height_m * 1e3
    return SampleSize(largest, width, height)


def contact_stiffness(settings, shape):
    """Normal stiffness kn (= kt) of the grain-grain, grain-wall and grain-platen contacts of a ``hooke/stiffness`` test.

    In the quasi-2D test with ``stiffness_per_layer_width`` the settings are per metre of layer width (PFC2D's
    unit-thickness discs) and are multiplied by the layer width. A missing wall stiffness is the grains'; a missing
    platen stiffness is the walls'.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture

    Returns
    -------
    tuple of 3 floats
        (grain-grain, grain-wall, grain-platen) stiffness (N/m).

    Examples
    --------
    >>> from dataclasses import replace
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> settings = replace(ShearSettings(), contact_model="hooke/stiffness", stiffness_n_per_m=1e3,
    ...                    wall_stiffness_n_per_m=4e4)
    >>> contact_stiffness(settings, GrainShape.sphere())
    (1000.0, 40000.0, 40000.0)
    """
    grain = settings.stiffness_n_per_m
    wall = settings.wall_stiffness_n_per_m if settings.wall_stiffness_n_per_m is not None else grain
    platen = settings.platen_stiffness_n_per_m if settings.platen_stiffness_n_per_m is not None else wall
    if settings.stiffness_per_layer_width:
        width = layer_width_m(settings, shape)
        grain, wall, platen = grain * width, wall * width, platen * width
    return float(grain), float(wall), float(platen)


def _unit_vectors(n=96):
    """``n`` nearly uniform unit vectors (a Fibonacci sphere)."""
    k = np.arange(n) + 0.5
    polar = np.arccos(1.0 - 2.0 * k / n)
    azimuth = np.pi * (1.0 + 5.0 ** 0.5) * k
    return np.column_stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)])


def smallest_contact_mass(shape, *, density=1.0, size=1.0):
    """The smallest effective mass that a contact force on the surface of a rigid grain of ``shape`` sees.

    A force along ``n`` at the point ``p`` (from the centre of mass) accelerates that point as a mass m_eff with
    1 / m_eff = 1 / m + (p x n)^T I^-1 (p x n). The minimum is taken over points on every sub-sphere's surface and
    over the normal and tangential directions there (kt = kn, so tangential springs count). A sphere gives m / 3.5.

    Parameters
    ----------
    shape : GrainShape
        Normalised to unit equivalent diameter.
    density : float, optional
        Solid density (kg/m3).
    size : float, optional
        The grain's equivalent diameter (m).

    Returns
    -------
    float
        The mass (kg).

    Examples
    --------
    >>> import math
    >>> from odec.clumps.shapes import GrainShape
    >>> mass = 2650.0 * math.pi / 6 * 1e-3 ** 3  # a 1 mm sphere
    >>> f"{smallest_contact_mass(GrainShape.sphere(), density=2650.0, size=1e-3) / mass:.4f}"
    '0.2857'
    """
    mass = density * shape.volume * size ** 3
    inverse = np.linalg.inv(density * np.asarray(shape.inertia, dtype=float) * size ** 5)
    u = _unit_vectors()
    radii = np.asarray(shape.radii) * size
    points = (np.asarray(shape.centres)[:, None, :] * size + radii[:, None, None] * u[None]).reshape(-1, 3)
    normals = np.tile(u, (len(radii), 1))
    zero = np.zeros(len(points))
    x, y, z = points.T
    cross = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], 1)
    form = np.transpose(cross, (0, 2, 1)) @ inverse @ cross  # (p x n)^T I^-1 (p x n) = n^T form n, per point
    normal = np.einsum("ki,kij,kj->k", normals, form, normals)
    plane = np.eye(3) - normals[:, :, None] * normals[:, None, :]  # tangential directions: the plane normal to n
    tangential = np.linalg.eigvalsh(plane @ form @ plane).max(axis=1)
    return 1.0 / (1.0 / mass + max(0.0, float(normal.max()), float(tangential.max())))


def linear_critical_timestep(settings, shape):
    """Critical time step of linear springs on the lightest grain: 2 sqrt(m_eff / k), velocity-Verlet's limit.

    ``m_eff`` is `smallest_contact_mass` of the smallest size class (each shape of a mixture). Grain pairs halve
    it; walls are immovable. The smaller of the grain-grain (stiffness kn) and grain-wall (wall or platen kn) limits
    is returned; ``timestep_fraction`` of it leaves room for a grain's several contacts at once.

    Parameters
    ----------
    settings : ShearSettings
        Of a ``hooke/stiffness`` test.
    shape : GrainShape or GrainMixture

    Returns
    -------
    float
        The critical time step (s).

    Examples
    --------
    >>> from dataclasses import replace
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> settings = replace(ShearSettings(), contact_model="hooke/stiffness", stiffness_n_per_m=1e3,
    ...                    wall_stiffness_n_per_m=4e4, platen_stiffness_n_per_m=1e4)
    >>> f"{linear_critical_timestep(settings, GrainShape.sphere()):.3e}"
    '8.729e-07'
    """
    size = min(settings.gradation.sizes_mm) * 1e-3
    k_grain, k_wall, k_platen = contact_stiffness(settings, shape)
    k_wall = max(k_wall, k_platen)
    limits = []
    for member in shape.members:
        m_eff = smallest_contact_mass(member, density=settings.density, size=size)
        limits.append(min(2.0 * math.sqrt(0.5 * m_eff / k_grain), 2.0 * math.sqrt(m_eff / k_wall)))
    return min(limits)


def _liggghts_number(value):
    """A number as LIGGGHTS reads it; refuses anything that is not a finite int or float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"not a number for a LIGGGHTS script: {value!r}")
    if not math.isfinite(value):
        raise InputError(f"not a finite number for a LIGGGHTS script: {value!r}")
    return str(int(value)) if isinstance(value, (int, np.integer)) else repr(float(value))


def _variables(values):
    return "".join(f"variable        {name} equal {_liggghts_number(v)}\n" for name, v in values.items())


def template_text(name="shear3d.in"):
    """The text of a LIGGGHTS script template from ``liggghts_templates/``.

    A source checkout (or an editable install) reads the repository's folder; a wheel carries a copy as
    ``odec.liggghts_templates``.

    Parameters
    ----------
    name : str, optional
        The template's file name.

    Returns
    -------
    str

    Examples
    --------
    >>> template_text("shear3d.in").startswith("# odec: direct shear test")
    True
    """
    checkout = Path(__file__).resolve().parents[2] / "liggghts_templates" / name
    if checkout.is_file():
        return checkout.read_text()
    return resources.files("odec.liggghts_templates").joinpath(name).read_text()


@dataclass
class ShearInputSet:
    """The files of one shear-test run directory: name -> text. ``write(directory)`` puts them on disk."""

    files: dict
    parameters: dict

    def write(self, directory):
        """Write the files into ``directory`` (created if missing).

        Parameters
        ----------
        directory : path

        Returns
        -------
        path
        """
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        for name, text in self.files.items():
            (directory / name).write_text(text)
        return directory


def make_input_set(settings, shape, *, source_clump_text=None):
    """The files of a run directory for ``settings`` with grains of ``shape`` (pure: writes nothing).

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture
        Of the settings' dimension.
    source_clump_text : str, optional
        The clump file the shape came from, kept beside the run for the record (LIGGGHTS does not read it).

    Returns
    -------
    ShearInputSet
        ``files`` (name -> text: the script ``in.shear``, its included parts, meshes, clump templates and
        ``parameters.json``) and ``parameters``.

    Raises
    ------
    InputError
        When the shape's dimension is not the test's, or a setting does not fit the shape (a gap a sub-sphere could
        slip into).

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> inputs = make_input_set(ShearSettings(), GrainShape.sphere())
    >>> sorted(inputs.files)
    ['consolidate.in', 'contact.in', 'friction.in', 'in.shear', 'lower_box.stl', 'parameters.json', 'params.in', 'particles.in', 'platen.stl', 'upper_box.stl', 'walls.in']
    """
    if shape.dimension != settings.dimension:
        raise InputError(f"a {shape.dimension}D grain shape ({shape.name!r}) in a {settings.dimension}D shear test")
    d = derive(settings, shape)
    L = settings.box_length_mm * 1e-3
    d_max = max(settings.gradation.sizes_mm) * 1e-3
    two_d = settings.dimension == 2
    # 2D: the layer between the frictionless planes is a little wider than the largest sphere
    W = layer_width_m(settings, shape)
    shear = settings.shear_mm * 1e-3
    flange_w = shear + 2.0 * d_max
    # Gap between the halves, as in a laboratory box, kept below 0.9 of the smallest sub-sphere diameter: no grain
    # can pass it, and no clump can wedge a small sphere into it (measured: with a gap of 0.14 mm, tips of the
    # Daytona clump's 0.05 mm spheres sat 0.1 mm deep in the slit).
    gap = box_gap_mm(settings, shape) * 1e-3
    zbot = -d.lower_height_m
    zfill_hi = zbot + d.fill_height_m
    zplaten0 = zfill_hi + 0.25 * d_max
    ztop = zplaten0 + 0.5 * d_max
    margin = 2.0 * d_max
    reach = 2.0 * shape.bounding_radius * d_max
    n_templates = len(_templates(settings, shape))
    seeds = liggghts_seeds(settings.seed, n_templates + 2)
    sigma = settings.sigma_kpa * 1e3
    d50 = settings.gradation.d50_mm * 1e-3
    vservo = vservo_preparation = _servo_speed(d)
    if settings.prepared_at_another_speed or settings.shears_at_another_timestep:
        # prepared as for a shear at consolidation_inertial_number, at timestep_fraction: the preparation's servo
        # speed and history interval are that test's
        preparation = derive(replace(settings, inertial_number=settings.consolidation_inertial_number
                                     if settings.prepared_at_another_speed else settings.inertial_number,
                                     shear_timestep_fraction=None), shape)
        vservo_preparation = _servo_speed(preparation)
        d = replace(d, history_every=preparation.history_every)
    # the shear's history interval: the preparation's, or about as long in time at the shear's own time step
    sheared = d if not settings.shears_at_another_timestep else replace(
        d, history_every=max(1, round(d.history_every * d.timestep_s / d.shear_timestep_s)))
    cons_chunk = max(200, int(round(0.05 * d50 / (vservo_preparation * d.timestep_s))))
    cons_budget_steps = int(10.0 * (zplaten0 - zbot) / (vservo_preparation * d.timestep_s))
    params = {
        "L": L, "W": W, "zbot": zbot, "ztop": ztop, "zplaten0": zplaten0,
        "xlo": -L / 2 - flange_w - margin, "xhi": L / 2 + flange_w + shear + margin,
        "ylo": -W / 2 - (0.0 if two_d else flange_w) - margin, "yhi": W / 2 + (0.0 if two_d else flange_w) + margin,
        "zlo": zbot - margin, "zhi": ztop + margin,
        "fill_xlo": -L / 2 + (0.5 * reach if two_d else 0.0), "fill_xhi": L / 2 - (0.5 * reach if two_d else 0.0),
        "fill_ylo": -INSERTION_SLAB_M / 2 if two_d else -W / 2, "fill_yhi": INSERTION_SLAB_M / 2 if two_d else W / 2,
        # all_in is off in 2D (the slab is thinner than any grain), so keep centres a bounding radius from the walls
        "fill_zlo": zbot + (0.5 * reach if two_d else 0.0), "fill_zhi": zfill_hi,
        "skin": SKIN_FRACTION * d50, "dt": d.timestep_s,
        "sigma": sigma, "d50": d50, "ngrains": settings.grains, "seed_insert": seeds[-1],
        "area_shrink": 1 if settings.normal_load == "stress" else 0,
        "v_insert": -0.5, "vapproach": APPROACH_SPEED, "g_prep": PREP_GRAVITY,
        "settle_steps": int(1.5 * math.sqrt(2.0 * d.fill_height_m / PREP_GRAVITY) / d.timestep_s) + 100,
        "platen_gap": shape.radii.max() * d_max + 0.05 * d50, "approach_chunk": 200,
        "approach_max_chunks": int(2.0 * (zplaten0 - zbot) / (APPROACH_SPEED * d.timestep_s) / 200) + 10,
        "vservo": vservo_preparation, "servo_gain": SERVO_GAIN[settings.contact_model],
        "vshear": d.shear_velocity_m_s, "nshear": d.shear_steps,
        # thermo output costs about 4 ms each here (it reduces over every grain and mesh): 20 per stage is
        # plenty for progress, 100 cost 17 % of a 300-sphere shear stage
        "nhist": d.history_every, "nthermo": max(1000, d.shear_steps // 20),
        "cons_chunk": cons_chunk, "cons_max_chunks": max(10, cons_budget_steps // cons_chunk),
        "force_tol": 0.02, "ke_tol": 1e-4,
        "ntry_mc": 1000000 if two_d else 10000,  # Monte Carlo points for the insertion region's volume
        # quasi-2D discs are plain spheres whose out-of-plane force is zeroed (fix setforce, see the template)
        "planar": int(two_d and shape.is_sphere),
    }
    criterion_window = _criterion_window(d.history_every, cons_chunk)
    if criterion_window > 1:  # only then: the inputs (and keys) of other runs stay the same
        params["cons_window"] = criterion_window
    if settings.target_void_ratio is not None:  # only then: the inputs (and keys) of other runs stay the same
        params.update(_density_variables(settings, shape, d, L, W))
    if settings.stop_after_peak:  # likewise
        params.update(_stop_variables(settings, sheared, L))
    if settings.settles_until_rest:  # likewise
        params["settle_chunk"] = int(math.ceil(params["settle_steps"] / SETTLE_CHUNKS))
        params["settle_max_chunks"] = SETTLE_CHUNKS
    if settings.servo_averages_force:  # likewise
        params["servo_window"] = settings.servo_window_steps
    if settings.prepared_at_another_speed:  # likewise: the shear's own servo speed
        params["vservo_shear"] = vservo
    if settings.shears_at_another_timestep:  # likewise: the shear's own time step and history interval
        params["dt_shear"] = d.shear_timestep_s
        params["nhist_shear"] = sheared.history_every
    if settings.generation_void_ratio is not None:  # likewise
        params.update(_growth_variables(settings, shape, d, L, W, params))
    converts = converts_shape(settings, shape)
    if converts:
        params.update(_conversion_variables(settings, shape, d, params))
    files = {
        "in.shear": _script(settings, own_criterion_window=criterion_window > 1, converts=converts),
        "params.in": "# odec: parameters of this run (SI units). Generated; edit in.shear's logic, not these.\n"
        + _variables(params),
        "contact.in": _contact_text(settings, shape),
        "friction.in": _friction_text(settings.friction, settings.wall_friction),
        "consolidate.in": template_text("consolidate.in"),
        **({"density.in": template_text("density.in")} if settings.target_void_ratio is not None else {}),
        **({"shear_stop.in": template_text("shear_stop.in")} if settings.stop_after_peak else {}),
        **({"settle.in": template_text("settle.in")} if settings.settles_until_rest else {}),
        **({"grow.in": template_text("grow.in")} if settings.generation_void_ratio is not None else {}),
        # a shape conversion grows spheres of the grains' sizes first, then replaces them (convert.in)
        "particles.in": (_particles_text(settings, GrainShape.sphere(), _sphere_seeds(settings, seeds),
                                         scale=params["grow_scale"]) if converts else
                         _particles_text(settings, shape, seeds, scale=params.get("grow_scale", 1.0))),
        **({"convert.in": _conversion_text(settings, shape, _conversion_seeds(settings, shape))} if converts else {}),
        "platen.stl": stl.format_ascii_stl(stl.plate(-L / 2, L / 2, -W / 2, W / 2, 0.0), "platen"),
        "walls.in": _walls_text(two_d),
    }
    # 2D: end walls and flanges along x only; the front and back planes close the layer over its height
    walls, flanges = (stl.end_walls, stl.end_flanges) if two_d else (stl.box_walls, stl.flange)
    files["lower_box.stl"] = stl.format_ascii_stl(
        stl.plate(-L / 2, L / 2, -W / 2, W / 2, zbot) + walls(-L / 2, L / 2, -W / 2, W / 2, zbot, -gap / 2)
        + flanges(-L / 2, L / 2, -W / 2, W / 2, -gap / 2, flange_w), "lower_box")
    files["upper_box.stl"] = stl.format_ascii_stl(
        walls(-L / 2, L / 2, -W / 2, W / 2, gap / 2, ztop) + flanges(-L / 2, L / 2, -W / 2, W / 2, gap / 2, flange_w),
        "upper_box")
    if two_d:
        files["planes.stl"] = stl.format_ascii_stl(
            stl.side_planes(params["xlo"], params["xhi"], -W / 2, W / 2, params["zlo"], params["zhi"]), "planes")
    if not shape.is_sphere:
        for member, file_name in zip(shape.members, _clump_files(shape)):
            files[file_name] = format_multisphere(
                member.centres, member.radii,
                comment=f"odec: clump {member.name}, normalised to equivalent diameter 1, centre of mass at origin")
        if source_clump_text is not None:
            files["clump_source.multisphere"] = source_clump_text
    templates = _templates(settings, shape)
    parameters = {
        "settings": settings.as_dict(),
        "shape": {"name": shape.name, "spheres_per_grain": int(len(shape.radii)),
                  "bounding_radius_per_diameter": shape.bounding_radius, "dimension": shape.dimension,
                  "members": [{"name": m.name, "spheres": int(len(m.radii)), "file": f}
                              for m, f in zip(shape.members, _clump_files(shape))],
                  "templates": [{"member": i, "size_mm": size * 1e3, "mass_fraction": w}
                                for i, size, w in templates],
                  # the shapes themselves, exactly: the folder alone says which grains it holds (not read by
                  # LIGGGHTS, so not part of the run key)
                  "definition": shape_record(shape)},
        "layer_width_m": W,
        "derived": asdict(sheared),  # the shear's history interval (the one its history is read with)
        "liggghts_variables": params,
        "seeds": {"user_seed": settings.seed, "templates": seeds[:n_templates], "distribution": seeds[n_templates],
                  "insertion": seeds[-1]},
        "odec_version": __version__,
    }
    files["parameters.json"] = json.dumps(parameters, indent=2, sort_keys=True) + "\n"
    return ShearInputSet(files=files, parameters=parameters)


def _servo_speed(derived):
    """The servo's saturating speed (m/s) for a test of these `DerivedQuantities`: gain SERVO_GAIN on the relative
    force error, up to 20 times the shear velocity (fast enough to follow dilation), at least 0.05 m/s."""
    return max(20.0 * derived.shear_velocity_m_s, 0.05)


def _criterion_window(history_every, cons_chunk):
    """How many history intervals the consolidation criterion averages the platen force over: 1 when an interval
    is at least `CRITERION_MIN_CHUNK_FRACTION` of a consolidation chunk, else enough intervals to span a chunk."""
    if history_every >= CRITERION_MIN_CHUNK_FRACTION * cons_chunk:
        return 1
    return int(math.ceil(cons_chunk / history_every))


def _script(settings, *, own_criterion_window=False, converts=False):
    """The main script: the template, with the densification stage (``density.in``) after the preparation's
    consolidation when the test has a target void ratio, the shear in chunks that stop after the peak
    (``shear_stop.in``) when it asks for that, and the consolidation criterion averaged over a window of its own
    (``cons_window`` history intervals, see `CRITERION_MIN_CHUNK_FRACTION`) when the history interval is short,
    and a servo on the platen force's moving mean (``servo_window`` steps) when the test asks for it, and the
    shear's own servo speed (``vservo_shear``) when the sample is prepared as for another shear speed, the shear's
    own time step (``dt_shear``) when it runs at another time step than the preparation, and a
    settle in chunks that ends once the grains are at rest (``settle.in``) when it asks for that.
    Tests without any of these get the template as it is."""
    script = template_text("shear3d.in")
    if own_criterion_window:
        script = script.replace(_one_line(script, "variable        ferr_avg equal"), _CRITERION_LINES)
    if settings.servo_averages_force:
        script = script.replace(_one_line(script, "variable        vz equal -${vservo}"), _SERVO_WINDOW_LINES)
    if settings.prepared_at_another_speed:  # the preparation's servo speed is vservo; the shear's, vservo_shear
        servo = _one_line(script, "variable        vz equal -${vservo}")
        shear = _one_line(script, 'print           "ODEC_STAGE shear')
        script = script.replace(shear, "# (odec: prepared as for another shear speed; the shear's servo saturates at "
                                       "its own speed)\n" + servo.replace("${vservo}", "${vservo_shear}") + shear)
    if settings.shears_at_another_timestep:  # the preparation ran at dt; the shear runs at dt_shear
        shear = _one_line(script, 'print           "ODEC_STAGE shear')
        means = _one_line(script, "fix             avg all ave/time 1 ${nhist} ${nhist}")
        script = script.replace(shear, _SHEAR_TIMESTEP_LINES + "unfix           avg\n" + means + shear)
    if settings.target_void_ratio is not None:
        line = _one_line(script, 'print           "ODEC_CONSOLIDATED stage=preparation')
        script = script.replace(line, line + "include         density.in\n")
    if settings.stop_after_peak:
        script = script.replace(_one_line(script, "run             ${nshear}"), "include         shear_stop.in\n")
    if settings.settles_until_rest:
        script = script.replace(_one_line(script, "run             ${settle_steps}"), "include         settle.in\n")
    if settings.generation_void_ratio is not None:
        last = _one_line(script, "run             ${settle_steps}")
        start = script.index(_one_line(script, "# ---- settle: grains fall"))
        settle = script[start:script.index(last, start) + len(last)]
        if settle.count("\n") != 5:
            raise RuntimeError("shear3d.in: the settle stage is not the five lines grow.in replaces")
        if converts:  # convert.in leaves its lid on as the platen, loaded: the approach finds it so
            platen = script.index(_one_line(script, "fix             platen all mesh/surface/stress file platen.stl"))
            end = script.index("\n", script.index("reference_point", platen)) + 1
            script = script[:platen] + "# (odec: the platen is convert.in's lid)\n" + script[end:]
        script = script.replace(settle, "# ---- generation: grains grow in place under a lid (grow.in) ----\n"
                                        "include         grow.in\n"
                                + ("# ---- shape conversion: each grown sphere becomes a clump (convert.in) ----\n"
                                   "include         convert.in\n" if converts else ""))
    return script


_CRITERION_LINES = """\
# (odec: the history interval is short against a consolidation chunk, so the criterion averages the platen force
# over the last cons_window intervals, one whole chunk: a limit cycle of the chunk's period averages out)
fix             avg_cons all ave/time 1 ${nhist} ${nhist} f_platen[3] ave window ${cons_window}
variable        ferr_avg equal 1.0-f_avg_cons/(${sigma}*${W}*(${L}-${area_shrink}*f_upper[7]))
"""


# shear_timestep_fraction: the shear's own time step, set once the sample is consolidated; its history and force
# means (fix avg, defined again) keep about the preparation's interval in time, nhist_shear steps
_SHEAR_TIMESTEP_LINES = """\
# (odec: the sample was prepared at the time step dt; only the shear runs at dt_shear, its history and force means
# every nhist_shear steps, about the preparation's interval in time)
timestep        ${dt_shear}
variable        nhist equal ${nhist_shear}
"""


# servo_window_steps: the servo's force error from the platen force averaged over the last servo_window steps
# (fix ave/time's moving window, updated every step) instead of each step's force
_SERVO_WINDOW_LINES = """\
# (odec: the servo reads the platen force averaged over the last servo_window steps, not each step's force: on
# soft contacts each step's force chatters between 0 and several times its target, and the saturating law then
# holds a biased mean)
fix             servo_force all ave/time 1 1 1 f_platen[3] ave window ${servo_window}
variable        ferr_servo equal 1.0-f_servo_force/(${sigma}*${W}*(${L}-${area_shrink}*f_upper[7]))
variable        vz equal -${vservo}*${servo_gain}*v_ferr_servo/(1.0+abs(${servo_gain}*v_ferr_servo))
"""


def _one_line(script, start):
    """The one whole line (with its newline) of ``script`` that starts with ``start``."""
    lines = [line for line in script.splitlines(keepends=True) if line.startswith(start)]
    if len(lines) != 1:
        raise RuntimeError(f"shear3d.in: {len(lines)} lines start with {start!r}, expected one")
    return lines[0]


def _stop_variables(settings, derived, length_m):
    """The LIGGGHTS variables of a shear that stops after the peak (``shear_stop.in``): chunks of whole history
    intervals, 1/STOP_CHUNKS of the path each, and the stop rule's thresholds."""
    window = max(1, settings.history_rows // STOP_CHUNKS)
    chunk = window * derived.history_every
    return {"stop_chunk": chunk, "stop_window": window, "stop_max_chunks": max(1, derived.shear_steps // chunk),
            "stop_min_disp": STOP_MIN_FRACTION * length_m, "stop_rise": STOP_RISE, "stop_quarter": STOP_QUARTER}


def _expected_solid(settings, shape, derived, length_m, width_m):
    """The grains' expected solid volume (3D, m3) or area in the plane (quasi-2D, m2), and the span it is spread
    over (m2 or m): the count times the mean by number (within 1 % of the inserted grains', see
    `_density_variables`)."""
    if settings.dimension == 2:
        sizes = np.asarray(settings.gradation.sizes_mm) * 1e-3
        fractions = settings.gradation.number_fractions(shape.volume)
        return settings.grains * float(np.sum(fractions * shape.area_unit * sizes ** 2)), length_m
    return derived.solid_volume_m3, length_m * width_m


# the dissertation protocol grows spheres and discs without being asked: say how to let them settle instead
_SETTLE_HINT = (", or let the grains settle under gravity (--generation-void-ratio settle, "
                'generation_void_ratio = "settle")')


def _growth_variables(settings, shape, derived, length_m, width_m, params):
    """The LIGGGHTS variables of the generation by growth (grow.in), and the insertion region below the lid's
    expected height; refuses void ratios the box cannot hold, and clumps in the quasi-2D layer. Clumps in 3D grow
    as spheres of their equivalent diameter and are then converted (`_conversion_text`)."""
    two_d = settings.dimension == 2
    if not shape.is_sphere and two_d:
        raise InputError(f"generation_void_ratio with the clumps of {shape.name!r} in the quasi-2D layer: the shape "
                         f"conversion replaces each grown disc by a clump at a random orientation, which LIGGGHTS "
                         f"inserts in the layer only in the template's own orientation; let the clumps settle "
                         f"(leave generation_void_ratio out) or use target_void_ratio")
    e = float(settings.generation_void_ratio)
    solid, span = _expected_solid(settings, shape, derived, length_m, width_m)
    height = solid * (1.0 + e) / span
    zbot = params["zbot"]
    if zbot + height > params["zplaten0"]:
        raise InputError(f"generation_void_ratio {e:g} needs the {settings.grains} grains {height * 1e3:.3g} mm high, "
                         f"more than the box holds ({(params['zplaten0'] - zbot) * 1e3:.3g} mm): give a lower void "
                         f"ratio{_SETTLE_HINT}")
    fill_top = zbot + GROWTH_FILL * height
    if fill_top <= params["fill_zlo"]:
        raise InputError(f"generation_void_ratio {e:g}: the sample would be {height * 1e3:.3g} mm high, too low to "
                         f"insert its grains: give more grains{_SETTLE_HINT}")
    scale = GROWTH_START_SCALE[settings.dimension]
    power = 2 if two_d else 3
    chunk_steps = max(50, int(math.ceil(params["settle_steps"] / GROWTH_CHUNKS)))
    return {"fill_zhi": fill_top, "e_gen": e, "gen_power": power,
            "gen_solid_factor": (math.pi if two_d else 4.0 * math.pi / 3.0) / scale ** power, "gen_span": span,
            "grow_scale": scale, "grow_end": 1.0 / scale, "grow_every": GROWTH_EVERY, "grow_chunks": GROWTH_CHUNKS,
            "grow_chunk_steps": chunk_steps, "grow_relax_steps": max(200, GROWTH_CHUNKS * chunk_steps // 4)}


def converts_shape(settings, shape):
    """Whether the test generates its sample by Das's shape conversion: clumps with a generation void ratio.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture

    Returns
    -------
    bool

    Examples
    --------
    >>> converts_shape(ShearSettings(generation_void_ratio=0.45), GrainShape.sphere())
    False
    """
    return settings.generation_void_ratio is not None and not shape.is_sphere


def _depth(depth):
    """A LIGGGHTS formula: how deep (m) a sub-sphere has crossed a penalty wall, ``depth`` when positive, else 0."""
    return f"(({depth})*(({depth})>0))"


def _conversion_variables(settings, shape, derived, params):
    """The LIGGGHTS variables of a shape conversion (convert.in): the insertion regions' radius, and the penalty
    stiffness, damping and steps of the relaxation. Stiffness and damping come from the lightest clump and the time
    step, so that both are resolved for any contact law: the penalty's period is 2 pi / CONVERSION_PENALTY_OMEGA_DT
    steps, the damping's time CONVERSION_DAMPING_STEPS steps (per sub-sphere: the clump's share)."""
    templates = _templates(settings, shape)
    lightest = min(settings.density * shape.members[i].volume * size ** 3 for i, size, _ in templates)
    spheres = max(len(shape.members[i].radii) for i, _, _ in templates)
    dt = derived.timestep_s
    return {"conv_rreg": CONVERSION_REGION_FRACTION * settings.gradation.d50_mm * 1e-3,
            "conv_dt": CONVERSION_STEP_FRACTION * dt,
            "conv_kpen": lightest * (CONVERSION_PENALTY_OMEGA_DT / (CONVERSION_STEP_FRACTION * dt)) ** 2,
            "conv_gamma": lightest / (spheres * CONVERSION_DAMPING_STEPS[0] * dt),
            "conv_gamma_unload": lightest / (spheres * CONVERSION_DAMPING_STEPS[1] * dt),
            "conv_relax_steps": CONVERSION_STEPS[0], "conv_unload_chunk": CONVERSION_STEPS[1],
            "conv_unload_chunks": CONVERSION_UNLOAD_CHUNKS}


def _sphere_seeds(settings, seeds):
    """The seeds of the spheres grown before a shape conversion: a template per size class, their distribution, and
    the insertion's (the last of the test's seeds, as for every insertion)."""
    n_classes = len(settings.gradation.sizes_mm)
    return liggghts_seeds(settings.seed, len(seeds) + n_classes + 1)[len(seeds):] + [seeds[-1]]


def _conversion_seeds(settings, shape):
    """The seeds of a shape conversion: its clump templates, one distribution per size class, one per grain."""
    templates = _templates(settings, shape)
    n_templates, n_classes = len(templates), len({size for _, size, _ in templates})
    first = n_templates + 2 + len(settings.gradation.sizes_mm) + 1
    return liggghts_seeds(settings.seed, first + n_templates + n_classes + settings.grains)[first:]


def _conversion_text(settings, shape, seeds):
    """convert.in: Das's shape conversion of the spheres grown in place (grow.in) into clumps.

    Each of the grown spheres (atom IDs 1..N, radii one of the size classes') is replaced by a clump of its size
    class, drawn from the shapes with a share in that class, its centre of mass at the sphere's centre and at a
    random orientation. ``seeds``: the clump templates', one per size class for the class distributions, then one
    per grain.

    A clump reaches beyond the sphere it replaces, through the box's walls where the sphere touched them, and the
    mesh walls would push a sub-sphere whose centre lies beyond them further out. So while the clumps relax their
    overlaps the mesh walls are off and penalty forces on every sub-sphere (``fix addforce``, one-sided, as stiff
    as a contact the time step resolves) keep the sub-spheres inside the box and below the lid, under viscous
    damping. The lid then goes and the sample expands, still damped, until it is at rest; the meshes return."""
    templates = _templates(settings, shape)
    files = _clump_files(shape)
    sizes = sorted({size for _, size, _ in templates})
    n = settings.grains
    if len(seeds) != len(templates) + len(sizes) + n:
        raise ValueError("conversion seeds: one per template, per size class and per grain")
    lines = [
        "# odec: shape conversion (Das 2007, chapters 2 and 7.3; Ashmawy et al. 2003), included after grow.in.",
        "# Each sphere grown in place is replaced by a clump of its size class at a random orientation, centre of",
        "# mass at the sphere's centre; the clump's equivalent diameter is the sphere's, so the solid volume, and the",
        "# void ratio of the generation, are kept. The clumps overlap where the spheres touched, and reach through",
        "# the walls where the spheres touched them: they relax under viscous damping (conv_gamma per sub-sphere),",
        "# held in the box and below the lid by one-sided penalty forces on every sub-sphere (conv_kpen), the mesh",
        "# walls off (they would push a sub-sphere whose centre is beyond them further out). The lid then goes, the",
        "# sample expands to rest, still damped, and the mesh walls return.",
        'print           "ODEC_STAGE convert"',
        "unfix           walls",
        "compute         conv_r all property/atom radius",
        "compute         conv_rmax all reduce max c_conv_r",
        "thermo_style    custom step atoms v_ke_grains c_conv_rmax",
        "thermo_modify   lost error norm no flush yes",
        "run             0",
    ]
    names = []
    for k, (i, size, _) in enumerate(templates):
        name = f"ptc{k + 1}"
        names.append((name, size))
        lines.append(_multisphere_template(settings, shape.members[i], size, name=name, seed=seeds[k],
                                           body_type=k + 1, file_name=files[i]))
    for c, size in enumerate(sizes):
        members = [(name, w) for (name, sz), (_, _, w) in zip(names, templates) if sz == size]
        total = sum(w for _, w in members)
        weights = " ".join(f"{name} {_liggghts_number(w / total)}" for name, w in members)
        lines.append(f"fix             conv_class{c + 1} all particledistribution/discrete "
                     f"{seeds[len(templates) + c]} {len(members)} {weights}")
    lines.append("# one insertion per sphere, into a sphere of conv_rreg around its centre (volume_limit: LIGGGHTS "
                 "refuses regions under 1e-10 m3 unless told); its size class from its radius")
    cuts = [0.25 * (a + b) for a, b in zip(sizes[:-1], sizes[1:])]  # radius midway between two classes
    seed_of = iter(seeds[len(templates) + len(sizes):])
    for i in range(1, n + 1):
        klass = "+".join(["1"] + [f"(c_conv_r[{i}]>{_liggghts_number(float(c))})" for c in cuts])
        lines += [f"variable        conv_k equal {klass}",
                  f"region          conv{i} sphere $(x[{i}]) $(y[{i}]) $(z[{i}]) ${{conv_rreg}} units box "
                  f"volume_limit 1e-30",
                  f"fix             conv{i} all insert/pack seed {next(seed_of)} distributiontemplate "
                  f"conv_class${{conv_k}} insert_every once overlapcheck no all_in no orientation random "
                  f"vel constant 0.0 0.0 0.0 particles_in_region 1 region conv{i} ntry_mc 1000"]
    lines += ["thermo_style    custom step atoms v_ke_grains",
              "uncompute       conv_rmax",
              "delete_atoms    group all",
              "unfix           integrate",
              "uncompute       ke_sph",
              *_CLUMP_INTEGRATOR,
              "run             1"]
    lines += [f"unfix           conv{i}" for i in range(1, n + 1)]
    lines += [
        "variable        ninserted equal ${natoms}",
        'print           "ODEC_CONVERTED atoms=${ninserted}"',
        "# penalty walls (the box's sides, its bottom and the lid, each pushing a sub-sphere that crosses it back),",
        "# viscous damping and a shorter time step: the deep overlaps give each clump many stiff contacts at once",
        "timestep        ${conv_dt}",
        "variable        conv_in_x atom ${conv_kpen}*(" + _depth("-0.5*${L}-x+c_conv_r") + "-"
        + _depth("x+c_conv_r-0.5*${L}") + ")",
        "variable        conv_in_y atom ${conv_kpen}*(" + _depth("-0.5*${W}-y+c_conv_r") + "-"
        + _depth("y+c_conv_r-0.5*${W}") + ")",
        "variable        conv_in_z atom ${conv_kpen}*(" + _depth("${zbot}-z+c_conv_r") + "-"
        + _depth("z+c_conv_r-${zlid_now}") + ")",
        "fix             conv_box all addforce v_conv_in_x v_conv_in_y v_conv_in_z",
        "fix             conv_damp all viscous ${conv_gamma}",
        "thermo_style    custom step atoms v_ke_grains",
        "thermo_modify   lost error norm no flush yes",
        "run             ${conv_relax_steps}",
        "# the overlaps are relaxed and every sub-sphere is in the box: the mesh walls and the lid (the platen mesh)",
        "# again, and lighter damping",
        "unfix           conv_box",
        "unfix           conv_damp",
        "fix             conv_damp all viscous ${conv_gamma_unload}",
        "fix             platen all mesh/surface/stress file platen.stl type 3 move 0.0 0.0 ${zlid_now} &",
        "                reference_point 0.0 0.0 ${zlid_now}",
        "fix             walls all wall/gran model ${wall_model} tangential history mesh n_meshes ${n_all_meshes} "
        "meshes ${box_meshes} platen",
        "variable        flid equal f_platen[3]",
        "thermo_style    custom step atoms v_ke_grains v_flid",
        "thermo_modify   lost error norm no flush yes",
        "run             0",
        'print           "ODEC_CONVERSION_RELAXED flid=${flid} ftarget=${ftarget} ke=${ke_grains}"',
        "# the lid, servoed as the platen is (saturating at vservo), unloads the sample to the test's normal force,",
        "# still damped; it stays on as the platen (the template's approach then finds it loaded)",
        "variable        conv_ferr equal 1.0-f_platen[3]/v_ftarget",
        "variable        conv_vz equal -${vservo}*${servo_gain}*v_conv_ferr/(1.0+abs(${servo_gain}*v_conv_ferr))",
        "variable        conv_zero equal 0.0",
        "fix             conv_lid_move all move/mesh mesh platen linear/variable v_conv_zero v_conv_zero v_conv_vz",
        "# judged on the lid force's mean over each chunk (a run's first and last step read it twice)",
        "fix             conv_favg all ave/time 1 ${conv_unload_chunk} ${conv_unload_chunk} f_platen[3]",
        "variable        conv_unloaded equal abs(1.0-f_conv_favg/v_ftarget)<${force_tol}",
        "variable        flid_avg equal f_conv_favg",
        "thermo_style    custom step atoms v_ke_grains v_flid f_platen[9]",
        "thermo_modify   lost error norm no flush yes",
        "variable        conv_chunk loop ${conv_unload_chunks}",
        "label           conv_unload",
        "run             ${conv_unload_chunk}",
        'if              "${conv_unloaded} == 1" then "jump SELF conv_unloaded"',
        "next            conv_chunk",
        "jump            SELF conv_unload",
        "label           conv_unloaded",
        "variable        conv_chunk delete",
        'print           "ODEC_CONVERSION_UNLOADED unloaded=${conv_unloaded} flid=${flid_avg} ftarget=${ftarget} '
        'zlid=$(f_platen[9]) ke=${ke_grains}"',
        "unfix           conv_lid_move",
        "unfix           conv_favg",
        "unfix           conv_damp",
        "uncompute       conv_r",
        "timestep        ${dt}",
        "thermo_style    custom step atoms v_ke_grains c_zmax_grains",
        "thermo_modify   lost error norm no flush yes",
        "run             0",
    ]
    return "\n".join(lines) + "\n"


def _density_variables(settings, shape, derived, length_m, width_m):
    """The LIGGGHTS variables of the densification stage: the target, where to stop, the friction steps and the
    grains' expected solid volume (3D, m3) or area (quasi-2D, m2) with the span it is spread over (m2 or m).

    The solid estimate is the grains' count times their mean volume by number; LIGGGHTS inserts each size class's
    share within a grain or two, so it is within 1 % of the inserted grains' (measured on 75 3D tests of 200 to
    6400 grains: 0.993 to 1.002). The test's void ratio is then measured exactly from its dump and checked against
    the target."""
    solid, span = _expected_solid(settings, shape, derived, length_m, width_m)
    return {"e_target": float(settings.target_void_ratio),
            "e_stop": float(settings.target_void_ratio) + DENSITY_STOP_MARGIN,
            "solid_estimate": float(solid), "solid_span": float(span), "mu_start": float(settings.preparation_friction),
            "mu_step": DENSITY_FRICTION_STEP, "mu_wall": float(settings.wall_friction)}


def default_gap_mm(settings, shape):
    """The gap (mm) between the box halves when none is given.

    ``gap_fraction`` D50, kept below 0.9 of the smallest sub-sphere's diameter: no grain can pass it, and no clump
    can wedge a small sphere into it (measured: with a gap of 0.14 mm, tips of the Daytona clump's 0.05 mm spheres
    sat 0.1 mm deep in the slit).

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture

    Returns
    -------
    float
        The gap (mm).

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> f"{default_gap_mm(ShearSettings(), GrainShape.sphere()):.4f}"
    '0.1875'
    """
    return min(settings.gap_fraction * settings.gradation.d50_mm, 0.9 * _narrowest_subsphere_mm(settings, shape))


def _narrowest_subsphere_mm(settings, shape):
    """Diameter (mm) of the smallest sub-sphere of the smallest size class."""
    return 2.0 * shape.smallest_radius * min(settings.gradation.sizes_mm)


def box_gap_mm(settings, shape):
    """The gap (mm) of this test: ``gap_mm`` if given, else `default_gap_mm`.

    A campaign gives every material the same ``gap_mm``.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture

    Returns
    -------
    float
        The gap (mm).

    Raises
    ------
    InputError
        When ``gap_mm`` is wider than the smallest sub-sphere: grains could slip between the box halves.

    Examples
    --------
    >>> from dataclasses import replace
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> box_gap_mm(replace(ShearSettings(), gap_mm=0.04), GrainShape.sphere())
    0.04
    """
    if settings.gap_mm is None:
        return default_gap_mm(settings, shape)
    narrowest = _narrowest_subsphere_mm(settings, shape)
    if settings.gap_mm > narrowest:
        raise InputError(f"gap_mm {settings.gap_mm:g} mm is wider than the smallest sub-sphere of {shape.name!r} "
                         f"({narrowest:.4g} mm across): grains could slip between the box halves; give a gap of "
                         f"at most {narrowest:.4g} mm (odec shear --gap-mm, a campaign's [box] gap_mm), or a clump "
                         f"whose smallest sub-sphere is larger")
    return float(settings.gap_mm)


def _walls_text(two_d):
    """The wall meshes: lower and upper box (type 2), in 2D also the frictionless front and back planes (type 3)."""
    lines = ["# odec: box meshes; the platen joins them after settling.",
             "fix             lower all mesh/surface/stress file lower_box.stl type 2 reference_point 0.0 0.0 0.0",
             "fix             upper all mesh/surface/stress file upper_box.stl type 2 reference_point 0.0 0.0 0.0"]
    if two_d:
        lines.append("fix             planes all mesh/surface file planes.stl type 3")
        lines.append('variable        box_meshes string "lower upper planes"')
        lines.append("variable        n_box_meshes equal 3")
    else:
        lines.append('variable        box_meshes string "lower upper"')
        lines.append("variable        n_box_meshes equal 2")
    lines.append("variable        n_all_meshes equal ${n_box_meshes}+1")
    lines.append(f'variable        insert_options string "{"all_in no orientation template" if two_d else "all_in yes orientation random"}"')
    return "\n".join(lines) + "\n"


def _friction_text(friction, wall_friction):
    """The friction matrix for atom types 1 grains, 2 walls, 3 platen (frictionless)."""
    mu = [[friction, wall_friction, 0.0], [wall_friction, wall_friction, 0.0], [0.0, 0.0, 0.0]]
    return ("fix             m_mu all property/global coefficientFriction peratomtypepair 3 "
            + " ".join(_liggghts_number(float(v)) for row in mu for v in row) + "\n")


def _contact_text(s, shape):
    n_types = 3
    lines = ["# odec: contact model. Atom types: 1 grains, 2 box walls, 3 frictionless platen."]
    if s.contact_model == "hertz":
        lines.append("variable        wall_model string hertz")
        lines.append("pair_style      gran model hertz tangential history")
    else:
        lines.append("variable        wall_model string hooke/stiffness")
        lines.append("pair_style      gran model hooke/stiffness tangential history")
        k_grain, k_wall, k_platen = contact_stiffness(s, shape)
        # kn = kt per pair of atom types: grain-grain, grain-wall and grain-platen (walls never touch each other)
        matrix = [[k_grain, k_wall, k_platen], [k_wall, k_wall, k_wall], [k_platen, k_wall, k_platen]]
        values = " ".join(_liggghts_number(float(v)) for row in matrix for v in row)
        lines.append(f"fix             m_kn all property/global kn peratomtypepair {n_types} {values}")
        lines.append(f"fix             m_kt all property/global kt peratomtypepair {n_types} {values}")
        # viscous damping (per unit effective mass, 1/s) giving the restitution for a median grain pair
        d50 = s.gradation.d50_mm * 1e-3
        m_eff = 0.5 * s.density * math.pi / 6.0 * d50 ** 3
        log_e = math.log(s.restitution)
        zeta = -log_e / math.sqrt(math.pi ** 2 + log_e ** 2)
        gammas = [[2.0 * zeta * math.sqrt(k / m_eff) for k in row] for row in matrix]
        gamma = " ".join(_liggghts_number(float(v)) for row in gammas for v in row)
        lines.append(f"fix             m_gn all property/global gamman peratomtypepair {n_types} {gamma}")
        lines.append(f"fix             m_gt all property/global gammat peratomtypepair {n_types} {gamma}")
    lines.append("pair_coeff      * *")
    e = _liggghts_number(float(s.youngs_modulus_pa))
    nu = _liggghts_number(float(s.poisson_ratio))
    rest = _liggghts_number(float(s.restitution))
    lines.append(f"fix             m_E all property/global youngsModulus peratomtype {e} {e} {e}")
    lines.append(f"fix             m_nu all property/global poissonsRatio peratomtype {nu} {nu} {nu}")
    lines.append(f"fix             m_e all property/global coefficientRestitution peratomtypepair {n_types} "
                 + " ".join([rest] * 9))
    lines.append(_friction_text(s.preparation_friction, s.wall_friction).rstrip())
    if s.contact_model == "hooke/stiffness":
        lines.append("fix             m_vc all property/global characteristicVelocity scalar 0.1")
    return "\n".join(lines) + "\n"


def _clump_files(shape):
    """Multisphere file name of each member shape (one shape: ``clump.multisphere``)."""
    members = shape.members
    return ["clump.multisphere"] if len(members) == 1 else [f"clump{i + 1}.multisphere" for i in range(len(members))]


def _templates(settings, shape):
    """(member index, size m, mass fraction) of every particle template: each size class times each shape with a
    share in it."""
    fractions = settings.gradation.mass_fractions
    shares = shape.shares(len(fractions))
    out = []
    for k, (size, fraction) in enumerate(zip(settings.gradation.sizes_mm, fractions)):
        for i in range(len(shape.members)):
            if shares[i, k] > 0:
                out.append((i, size * 1e-3, float(fraction * shares[i, k])))
    return out


# the integrator of clumps, their kinetic energy and dump columns (particles.in, or convert.in once it has them)
_CLUMP_INTEGRATOR = ("atom_modify     sort 0 0.0",
                     "fix             integrate all multisphere",
                     "compute         ke_ms all ke/multisphere",
                     "variable        ke_grains equal c_ke_ms",
                     'variable        dump_columns string "id mol type x y z vx vy vz radius"')


def _multisphere_template(s, member, size, *, name, seed, body_type, file_name):
    """The ``fix particletemplate/multisphere`` line of one clump template: ``member`` at equivalent diameter
    ``size`` (m), its mass and inertia from the exact union, kept in the plane in the quasi-2D layer."""
    mass = s.density * member.volume * size ** 3
    inertia = s.density * member.inertia * size ** 5
    tensor = " ".join(_liggghts_number(float(inertia[a, b]))
                      for a, b in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))
    return (f"fix             {name} all particletemplate/multisphere {seed} atom_type 1 density constant "
            f"{_liggghts_number(float(s.density))} nspheres {max(len(member.radii), 2)} ntry 100000 spheres file "
            f"{file_name} scale {_liggghts_number(float(size))} type {body_type} mass "
            f"{_liggghts_number(float(mass))} inertia_tensor {tensor} use_density"
            + (" fflag on off on tflag off on off" if s.dimension == 2 else ""))


def _particles_text(s, shape, seeds, *, scale=1.0):
    """particles.in: the grain templates (spheres inserted at ``scale`` of their size when they grow in place), their
    distribution and the integrator."""
    templates = _templates(s, shape)
    files = _clump_files(shape)
    lines = ["# odec: grain templates (one per size class and shape), their mass-fraction distribution, the "
             "integrator."]
    names = []
    rho = _liggghts_number(float(s.density))
    for k, (i, size, _) in enumerate(templates):
        member = shape.members[i]
        name = f"pts{k + 1}"
        names.append(name)
        if member.is_sphere:
            lines.append(f"fix             {name} all particletemplate/sphere {seeds[k]} atom_type 1 "
                         f"density constant {rho} radius constant {_liggghts_number(float(0.5 * size * scale))}")
        else:
            lines.append(_multisphere_template(s, member, size, name=name, seed=seeds[k], body_type=k + 1,
                                               file_name=files[i]))
    weights = " ".join(f"{n} {_liggghts_number(w)}" for n, (_, _, w) in zip(names, templates))
    lines.append(f"fix             grains all particledistribution/discrete {seeds[len(templates)]} {len(templates)} "
                 f"{weights}")
    if shape.is_sphere:
        lines.append("fix             integrate all nve/sphere")
        lines.append("compute         ke_sph all ke")
        lines.append("variable        ke_grains equal c_ke_sph")
        lines.append('variable        dump_columns string "id type x y z vx vy vz radius"')
    else:
        # spatial sorting of atoms (LIGGGHTS' default, every 1000 steps) speeds plain spheres up by about 10 %; it
        # slowed the Daytona clumps down by 15 %, so clumps keep their insertion order
        lines.extend(_CLUMP_INTEGRATOR)
    return "\n".join(lines) + "\n"


def run_key(settings, shape, inputs=None):
    """A short hash of what defines a run: its settings and every file LIGGGHTS reads; stable across sessions.

    The files are the rendered script, parameters, contact and particle files, meshes and clump templates. Anything
    that changes what LIGGGHTS reads (a template, a module constant such as the servo gain or the skin, the grain
    shape) changes the key, so a campaign never takes an older run's results for this one. ``parameters.json``
    (odec's record of the run) and the copied source clump are not read by LIGGGHTS and do not count.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture
    inputs : ShearInputSet, optional
        The run's input set when already made (`make_input_set`).

    Returns
    -------
    str
        12 hexadecimal digits.

    Examples
    --------
    >>> from dataclasses import replace
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> key = run_key(ShearSettings(), GrainShape.sphere())
    >>> len(key), key == run_key(replace(ShearSettings(), seed=2), GrainShape.sphere())
    (12, False)
    """
    inputs = inputs if inputs is not None else make_input_set(settings, shape)
    files = {name: hashlib.sha256(text.encode()).hexdigest() for name, text in sorted(inputs.files.items())
             if name not in _UNREAD_FILES}
    payload = json.dumps({"settings": settings.as_dict(), "files": files}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:12]


_UNREAD_FILES = ("parameters.json", "clump_source.multisphere")
