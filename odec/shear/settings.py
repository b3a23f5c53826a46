"""The settings of a direct shear test, and their schema.

Each setting's name, unit, default, allowed range and help are written once, as the metadata of a
`ShearSettings` field. From that one place come:

- the checks `ShearSettings` makes of its own values (`check_setting`);
- the command-line options of ``odec shear`` and ``odec demo`` (``option``);
- the keys of a campaign file's ``[contact]``, ``[numerics]`` and ``[loading]`` tables, and the ranges its
  ``[box]`` keys are checked against (``table`` and ``key``).

``SETTINGS`` maps each field name to its `Setting`.
"""

import math
import re
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from ..errors import InputError
from .gradation import DEFAULT_CU, DEFAULT_D50_MM, Gradation

CONTACT_MODELS = ("hertz", "hooke/stiffness")
# "stress": the servo holds sigma on the current shear-plane area W (L - d); "force": it holds the vertical force
# sigma L W (the dissertation's constant vertical force) and stresses are forces over the nominal area L W
NORMAL_LOADS = ("stress", "force")
MIN_HEIGHT_GRAINS = 2  # a sample lower than two median grains has no shear plane through grains
# ASTM D3080 (direct shear of soils): specimen width at least 10, and initial thickness at least 6, times the
# largest particle, and the width at least twice the thickness (setup.SampleSize judges a sample by them). A sample
# estimated taller than its box is wide is refused; one between is run and described as thicker than the standard.
ASTM_D3080_WIDTH_RATIO = 10.0
ASTM_D3080_THICKNESS_RATIO = 6.0
ASTM_D3080_WIDTH_PER_THICKNESS = 2.0
MAX_HEIGHT_PER_WIDTH = 1.0
DEFAULT_SHEAR_FRACTION = 0.4  # shear displacement / box length when none is given
VOID_RATIO_TOLERANCE = 0.02  # a test prepared to a target void ratio must end its consolidation this close to it
_PROTOCOL_NAME = re.compile(r"[a-z][a-z0-9_-]{0,31}")


@dataclass(frozen=True)
class Setting:
    """One shear setting's schema: what it is, its unit and what values it takes.

    ``kind`` is float, int, str or bool. ``low`` and ``high`` bound it inclusively, ``above`` exclusively (a
    positive quantity has ``above=0``); ``choices`` lists the values a text setting takes; ``optional`` lets it
    be None (then ``derived`` says what it takes instead). ``option`` is its command-line option (None: not
    offered there), ``table`` and ``key`` its place in a campaign file (None: set by the campaign's structure,
    such as the grid or the box).
    """

    name: str
    kind: type
    unit: str
    help: str
    low: float | None = None
    high: float | None = None
    above: float | None = None
    choices: tuple = ()
    optional: bool = False
    option: str | None = None
    table: str | None = None
    key: str | None = None
    derived: str = ""  # for an optional setting: what it is when left None

    @property
    def campaign_key(self):
        return self.key or self.name

    def describe(self):
        """The allowed values, in words: "in [0, 10]", "> 0", "one of 'hertz', 'hooke/stiffness'".

        Returns
        -------
        str
        """
        parts = []
        if self.choices:
            parts.append("one of " + ", ".join(map(repr, self.choices)))
        if self.above is not None:
            parts.append(f"> {self.above:g}")
        if self.low is not None and self.high is not None:
            parts.append(f"in [{self.low:g}, {self.high:g}]")
        elif self.low is not None:
            parts.append(f">= {self.low:g}")
        elif self.high is not None:
            parts.append(f"<= {self.high:g}")
        return ", ".join(parts)


def _setting(default=None, *, kind, unit="", help, factory=None, **schema):
    """A ShearSettings field whose metadata is its `Setting` (named later, from the field's name)."""
    metadata = {"setting": dict(kind=kind, unit=unit, help=help, **schema)}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


def check_setting(setting, value):
    """A setting's value, if its schema allows it.

    Parameters
    ----------
    setting : Setting
        The schema (``SETTINGS[name]``).
    value : object
        The value, in the setting's unit.

    Returns
    -------
    object
        ``value`` itself.

    Raises
    ------
    InputError
        Naming the setting and what it takes: a wrong kind, NaN or infinite, out of range, not among its choices,
        or None for a setting that is not optional.

    Examples
    --------
    >>> check_setting(SETTINGS["friction"], 0.3)
    0.3
    >>> check_setting(SETTINGS["friction"], 12.0)
    Traceback (most recent call last):
    ...
    odec.errors.InputError: friction must lie in [0, 10], got 12.0
    """
    name = setting.name
    if value is None:
        if setting.optional:
            return value
        raise InputError(f"{name} is required")
    kind = setting.kind
    if kind is int and (isinstance(value, bool) or not isinstance(value, (int, np.integer))):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    if kind in (float, int):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise InputError(f"{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise InputError(f"{name} must be finite, got {value!r}")
        low_ok = setting.low is None or value >= setting.low
        high_ok = setting.high is None or value <= setting.high
        above_ok = setting.above is None or value > setting.above
        if not (low_ok and high_ok and above_ok):
            if setting.low is not None and setting.high is not None:
                raise InputError(f"{name} must lie in [{setting.low:g}, {setting.high:g}], got {value!r}")
            raise InputError(f"{name} must be {setting.describe()}, got {value!r}")
    elif kind is bool:
        if not isinstance(value, bool):
            raise InputError(f"{name} must be true or false, got {value!r}")
    elif kind is str:
        if not isinstance(value, str):
            raise InputError(f"{name} must be text, got {value!r}")
    if setting.choices and value not in setting.choices:
        raise InputError(f"{name} must be one of {', '.join(map(repr, setting.choices))}, got {value!r}")
    return value


@dataclass(frozen=True)
class ShearSettings:
    """A direct shear test (3D box, or the quasi-2D monolayer). Lengths in mm, stresses in kPa, moduli in Pa,
    stiffnesses in N/m, density in kg/m3; the unit of each field is in its schema (``SETTINGS[name].unit``)."""

    sigma_kpa: float = _setting(200.0, kind=float, unit="kPa", above=0.0, help="normal stress")
    grains: int = _setting(800, kind=int, low=1, high=1_000_000, option="--grains", help="grains per test")
    seed: int = _setting(1, kind=int, low=0, option="--seed",
                         help="user seed; LIGGGHTS' seeds derive from it")
    gradation: Gradation = field(default_factory=lambda: Gradation.from_d50_cu(DEFAULT_D50_MM, DEFAULT_CU))
    box_length_mm: float = _setting(4.0, kind=float, unit="mm", low=1e-3, high=1e4, key="length_mm",
                                    help="box length, along the shear")
    box_width_mm: float = _setting(4.0, kind=float, unit="mm", low=1e-3, high=1e4, key="width_mm",
                                   help="box width, across the shear (3D)")
    friction: float = _setting(0.5, kind=float, low=0.0, high=10.0, option="--friction", table="contact",
                               help="inter-particle friction coefficient")
    preparation_friction: float = _setting(
        0.25, kind=float, low=0.0, high=10.0, option="--preparation-friction", table="contact",
        help="inter-particle friction while the sample is packed (0 densest, = friction loosest)")
    wall_friction: float = _setting(0.0, kind=float, low=0.0, high=10.0, option="--wall-friction", table="contact",
                                    help="box wall and flange friction (the platen is always frictionless)")
    density: float = _setting(2500.0, kind=float, unit="kg/m3", low=1.0, high=1e5, option="--density",
                              table="contact", help="grain density")
    youngs_modulus_pa: float = _setting(1.0e8, kind=float, unit="Pa", above=0.0, option="--youngs-modulus",
                                        table="contact",
                                        help="Young's modulus of Hertz contacts (LIGGGHTS takes 5e6 to 1e9 Pa)")
    poisson_ratio: float = _setting(0.3, kind=float, low=0.0, high=0.49, option="--poisson-ratio", table="contact",
                                    help="Poisson's ratio of Hertz contacts")
    restitution: float = _setting(0.5, kind=float, low=0.05, high=1.0, option="--restitution", table="contact",
                                  help="coefficient of restitution (sets the contacts' viscous damping)")
    contact_model: str = _setting("hertz", kind=str, choices=CONTACT_MODELS, option="--contact-model",
                                  table="contact", key="model", help="contact law")
    stiffness_n_per_m: float = _setting(1.0e4, kind=float, unit="N/m", above=0.0, option="--stiffness",
                                        table="contact", help="hooke/stiffness only: kn = kt between grains")
    wall_stiffness_n_per_m: float | None = _setting(
        None, kind=float, unit="N/m", above=0.0, optional=True, option="--wall-stiffness", table="contact",
        derived="the grains' stiffness", help="hooke/stiffness only: kn = kt between grains and the box walls and flanges")
    platen_stiffness_n_per_m: float | None = _setting(
        None, kind=float, unit="N/m", above=0.0, optional=True, option="--platen-stiffness", table="contact",
        derived="the walls' stiffness", help="hooke/stiffness only: kn = kt between grains and the platen")
    # quasi-2D, hooke/stiffness: the stiffnesses are per metre of layer width (PFC2D's discs are 1 m thick), so
    # the spheres' kn is the given value times the layer width (m)
    stiffness_per_layer_width: bool = _setting(
        False, kind=bool, table="contact",
        help="quasi-2D, hooke/stiffness: the stiffnesses are per metre of layer width, as PFC2D's 1 m thick discs")
    timestep_fraction: float = _setting(
        0.2, kind=float, low=1e-3, high=0.5, option="--timestep-fraction", table="numerics",
        help="time step as a fraction of the smallest sub-sphere's Rayleigh time (Hertz) or of the linear "
             "springs' critical step (hooke/stiffness)")
    inertial_number: float = _setting(1.0e-3, kind=float, low=1e-6, high=0.1, option="--inertial-number",
                                      table="numerics", help="inertial number that sets the shear velocity")
    consolidation_inertial_number: float | None = _setting(
        None, kind=float, low=1e-6, high=0.1, optional=True, option="--consolidation-inertial-number",
        table="numerics", derived="inertial_number: the test is prepared at its shear speed",
        help="prepare the sample as for a shear at this inertial number: the servo's speed, the consolidation's "
             "chunks and budget and the history interval come from its shear velocity, and only the shear runs at "
             "inertial_number (the servo's gain grows with its speed: prepared at twice the dissertation "
             "protocol's speed, a Daytona sample never consolidated; docs/validation/speed/)")
    shear_timestep_fraction: float | None = _setting(
        None, kind=float, low=1e-3, high=0.5, optional=True, option="--shear-timestep-fraction",
        table="numerics", derived="timestep_fraction: the shear runs at the preparation's time step",
        help="run only the shear at this fraction of the critical step (as timestep_fraction): the sample is "
             "prepared at timestep_fraction, byte for byte the test's own sample, so two time steps compare on one "
             "sample; the force means and the history keep the preparation's interval in time")
    shear_displacement_mm: float | None = _setting(
        None, kind=float, unit="mm", above=0.0, high=1e4, optional=True, key="shear_mm",
        derived="0.4 x the box length", help="shear displacement")
    gap_fraction: float = _setting(0.5, kind=float, low=0.0, high=0.9,
                                   help="gap between the box halves / D50 (capped below the smallest sub-sphere)")
    gap_mm: float | None = _setting(
        None, kind=float, unit="mm", above=0.0, high=1e3, optional=True, option="--gap-mm",
        derived="gap_fraction x D50, below the smallest sub-sphere",
        help="gap between the box halves, the same for every material of a campaign")
    history_rows: int = _setting(400, kind=int, low=10, high=100_000, option="--history-rows", table="numerics",
                                 help="rows of the shear history (stress, dilation) LIGGGHTS writes")
    servo_window_steps: int | None = _setting(
        None, kind=int, low=1, high=100_000, optional=True, option="--servo-window", table="numerics",
        derived="none: the servo reads each step's platen force",
        help="the servo acts on the platen force averaged over the last N steps (a moving window) instead of each "
             "step's force (N = 1, as when not given); on soft linear contacts each step's force chatters between "
             "0 and 3-4 x its target and the saturating servo then holds the mean 1-3 % high (docs/shear.md)")
    dimension: int = _setting(3, kind=int, choices=(2, 3),
                              help="3: the box; 2: the quasi-2D monolayer (box_width_mm is then the layer, set from "
                                   "the largest sphere)")
    protocol: str = _setting("default", kind=str, help="the named protocol these settings come from "
                                                      "(odec.shear.protocols)")
    normal_load: str = _setting(
        "stress", kind=str, choices=NORMAL_LOADS, option="--normal-load", table="loading",
        help="stress: the servo holds sigma on the shrinking shear plane W (L - d); force: the constant vertical "
             "force sigma L W, stresses over the nominal area (the dissertation's)")
    target_void_ratio: float | None = _setting(
        None, kind=float, above=0.0, high=5.0, optional=True, option="--target-void-ratio", table="loading",
        derived="the void ratio the preparation friction gives",
        help="void ratio to prepare the sample to (within 0.02; quasi-2D: of areas), by lowering the grains' "
             "friction from preparation_friction in steps, each followed by a consolidation")
    generation_void_ratio: float | None = _setting(
        None, kind=float, above=0.0, high=5.0, optional=True, option="--generation-void-ratio", table="loading",
        derived="none: the grains settle under gravity",
        help="generate the sample at this void ratio (quasi-2D: of areas) by growing the grains in place, at "
             "preparation_friction, in the box closed at the height that gives it (PFC's radius expansion, as the "
             "dissertation generated its samples); 3D clumps grow as spheres of their size, each then replaced by "
             "its clump at a random orientation (the dissertation's shape conversion); not for quasi-2D clumps")
    settle_until_rest: bool = _setting(
        False, kind=bool, option="--settle-until-rest", table="loading",
        help="end the settle under gravity once the grains are at rest (their kinetic energy below the "
             "consolidation's ke_tol of the target platen force times D50 at two checks in a row), at most the fixed "
             "settle's steps; no effect on grains grown in place (generation_void_ratio)")
    stop_after_peak: bool = _setting(
        False, kind=bool, option="--stop-after-peak", table="loading",
        help="end the shear once the peak has passed: when the shear stress (mean over 1/40 of the path) has not "
             "risen 1 % above its maximum over the last quarter of the path travelled, after at least 0.1 of the box "
             "length; the shear displacement is then the most it shears")

    def __post_init__(self):
        for name, setting in SETTINGS.items():
            check_setting(setting, getattr(self, name))
        if not _PROTOCOL_NAME.fullmatch(self.protocol):
            raise InputError(f"protocol must be a short lower-case name, got {self.protocol!r}")
        if self.stiffness_per_layer_width and (self.dimension != 2 or self.contact_model != "hooke/stiffness"):
            raise InputError("stiffness_per_layer_width applies to the quasi-2D test with hooke/stiffness contacts")
        if self.contact_model == "hertz" and not 5e6 <= self.youngs_modulus_pa <= 1e9:
            raise InputError(f"youngs_modulus_pa must lie in [5e6, 1e9] Pa for LIGGGHTS, got {self.youngs_modulus_pa!r}")
        if not isinstance(self.gradation, Gradation):
            raise InputError("gradation must be a Gradation")
        if self.target_void_ratio is not None and self.preparation_friction > self.friction:
            raise InputError(f"target_void_ratio densifies the sample by lowering the friction from "
                             f"preparation_friction ({self.preparation_friction:g}), which must not exceed the "
                             f"test's friction ({self.friction:g}): a sample packed at a higher friction than "
                             f"it is sheared at collapses when the test's friction is set")
        if self.target_void_ratio is not None and self.generation_void_ratio is not None:
            raise InputError("give target_void_ratio (densify a settled sample) or generation_void_ratio (grow the "
                             "grains in place at that void ratio), not both")
        self._check_sample_fits_box()

    def _check_sample_fits_box(self):
        d50 = self.gradation.d50_mm
        if self.dimension == 2:
            if self.box_length_mm < 5.0 * d50:
                raise InputError(f"box length {self.box_length_mm:.4g} mm is shorter than five median grains "
                                 f"(D50 = {d50:.4g} mm)")
            area_mm2 = self.grains * float(np.sum(self.gradation.number_fractions(math.pi / 6.0) * math.pi / 4.0
                                                  * np.asarray(self.gradation.sizes_mm) ** 2))
            height = area_mm2 / (0.8 * self.box_length_mm)
            if height < MIN_HEIGHT_GRAINS * d50:
                raise InputError(f"{self.grains} discs fill the {self.box_length_mm:.4g} mm box only about "
                                 f"{height:.3g} mm high; a shear test needs at least {MIN_HEIGHT_GRAINS} grains "
                                 f"of height")
            self._check_not_too_tall(height, self.box_length_mm, f"{self.box_length_mm:.4g} mm box")
            return
        if min(self.box_length_mm, self.box_width_mm) < 5.0 * d50:
            raise InputError(
                f"box {self.box_length_mm:.4g} x {self.box_width_mm:.4g} mm is smaller than five median grains "
                f"(D50 = {d50:.4g} mm); enlarge the box or use smaller grains"
            )
        solid_mm3 = self.grains * float(np.sum(
            self.gradation.number_fractions(math.pi / 6.0) * math.pi / 6.0 * np.asarray(self.gradation.sizes_mm) ** 3))
        height = solid_mm3 / (0.6 * self.box_length_mm * self.box_width_mm)
        if height < MIN_HEIGHT_GRAINS * d50:
            needed = int(math.ceil(self.grains * MIN_HEIGHT_GRAINS * d50 / height))
            raise InputError(
                f"{self.grains} grains fill the {self.box_length_mm:.4g} x {self.box_width_mm:.4g} mm box only about "
                f"{height:.3g} mm high ({height / d50:.2g} median grains); a shear test needs at least "
                f"{MIN_HEIGHT_GRAINS} grains of height: use about {needed} grains or a smaller box")
        self._check_not_too_tall(height, min(self.box_length_mm, self.box_width_mm),
                                 f"{self.box_length_mm:.4g} x {self.box_width_mm:.4g} mm box")

    def _check_not_too_tall(self, height_mm, width_mm, box):
        """Refuse a sample estimated taller than its box is wide: a column, not a direct shear sample (ASTM D3080
        asks for a width at least twice the thickness)."""
        if height_mm > MAX_HEIGHT_PER_WIDTH * width_mm:
            half = int(self.grains * width_mm / (ASTM_D3080_WIDTH_PER_THICKNESS * height_mm))
            raise InputError(
                f"{self.grains} grains fill the {box} about {height_mm:.3g} mm high, taller than the box is wide "
                f"({width_mm:.4g} mm): a column, not a direct shear sample, which ASTM D3080 makes at least "
                f"{ASTM_D3080_WIDTH_PER_THICKNESS:g} times as wide as thick; use at most about {half} grains or a "
                f"larger box")

    @property
    def shear_mm(self):
        # by default 0.4 of the box length: far enough for the peak to pass and the stress to settle (the
        # dissertation shears 0.4 L spheres and 0.525 L Daytona clumps; at 0.15 L, 9 of 10 Daytona curves still rose)
        return (self.shear_displacement_mm if self.shear_displacement_mm is not None
                else DEFAULT_SHEAR_FRACTION * self.box_length_mm)

    @property
    def prepared_at_another_speed(self):
        """Whether the sample is prepared as for a shear at ``consolidation_inertial_number`` rather than at the
        test's own ``inertial_number`` (None, or the same number: the same test, with the same inputs and key)."""
        return (self.consolidation_inertial_number is not None
                and self.consolidation_inertial_number != self.inertial_number)

    @property
    def shears_at_another_timestep(self):
        """Whether only the shear runs at ``shear_timestep_fraction`` of the critical step, the sample prepared at
        ``timestep_fraction`` (None, or the same fraction: the same test, with the same inputs and key)."""
        return self.shear_timestep_fraction is not None and self.shear_timestep_fraction != self.timestep_fraction

    @property
    def settles_until_rest(self):
        """Whether the settle under gravity ends once the grains are at rest (``settle_until_rest`` on a sample that
        settles; grains grown in place have no settle stage, and keep their inputs and key)."""
        return self.settle_until_rest and self.generation_void_ratio is None

    @property
    def servo_averages_force(self):
        """Whether the servo reads a moving mean of the platen force (``servo_window_steps`` of 2 or more) rather
        than each step's force (None or 1: the same test, with the same inputs and key)."""
        return self.servo_window_steps is not None and self.servo_window_steps > 1

    def as_dict(self):
        """The settings as a JSON-ready dict (hashed into the run key): every field, the gradation as lists, and the
        shear displacement (mm).

        Returns
        -------
        dict
        """
        data = asdict(self)
        data["gradation"] = {"sizes_mm": list(self.gradation.sizes_mm),
                             "mass_fractions": list(self.gradation.mass_fractions)}
        data["shear_displacement_mm"] = self.shear_mm
        # added later than the others: runs that do not use them keep their keys
        if data["target_void_ratio"] is None:
            del data["target_void_ratio"]
        if not self.settles_until_rest:
            del data["settle_until_rest"]
        if not data["stop_after_peak"]:
            del data["stop_after_peak"]
        if data["generation_void_ratio"] is None:
            del data["generation_void_ratio"]
        if not self.servo_averages_force:
            del data["servo_window_steps"]
        if not self.prepared_at_another_speed:
            del data["consolidation_inertial_number"]
        if not self.shears_at_another_timestep:
            del data["shear_timestep_fraction"]
        return data


SETTINGS = {f.name: Setting(name=f.name, **f.metadata["setting"]) for f in fields(ShearSettings)
            if "setting" in f.metadata}


def settings_in_table(table):
    """The settings a campaign file's ``[table]`` holds, by their key there.

    Parameters
    ----------
    table : str
        ``"contact"``, ``"numerics"`` or ``"loading"``.

    Returns
    -------
    dict of str to Setting

    Examples
    --------
    >>> print(*sorted(settings_in_table("numerics")))
    consolidation_inertial_number history_rows inertial_number servo_window_steps shear_timestep_fraction timestep_fraction
    >>> settings_in_table("contact")["model"].name
    'contact_model'
    """
    return {s.campaign_key: s for s in SETTINGS.values() if s.table == table}


def default_of(name):
    """The default value of a `ShearSettings` field.

    Parameters
    ----------
    name : str
        The field.

    Returns
    -------
    object
        Its default (None for a setting derived from others when left out).

    Examples
    --------
    >>> default_of("friction"), default_of("gap_mm")
    (0.5, None)
    """
    found = {f.name: f for f in fields(ShearSettings)}[name]
    return found.default
