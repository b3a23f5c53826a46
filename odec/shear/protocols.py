"""Named shear-test protocols: complete, documented sets of settings a campaign or ``odec shear`` starts from.

``default``       odec's own protocol for users' sands (Hertz contacts, E = 1e8 Pa), its grain friction calibrated
                  on rounded particles against the laboratory (``docs/validation/calibration/``).
``dissertation``  chapter 7 of Das's dissertation (PFC2D / PFC3D), as printed, with every choice the text leaves
                  open made and documented here (see ``docs/protocols.md``).

A protocol gives defaults; a campaign key or a command-line option given explicitly still wins, and the run's
``settings.protocol`` records the protocol it started from.
"""

from dataclasses import dataclass, field

from ..errors import InputError
from .gradation import DEFAULT_D50_MM
from .settings import ShearSettings

# PFC's linear contact model puts the two bodies' springs in series: two balls (or a ball and a wall) of
# kn = ks = 1e3 N/m touch with K = 1e3 * 1e3 / (1e3 + 1e3) = 500 N/m (chapter 7.3). In 2D (chapter 7.2) the
# balls and walls have 1e7 N/m per metre of disc thickness, so a contact has 5e6 N/m per metre of layer width.
DAS_3D_PARTICLE_STIFFNESS = 1.0e3  # N/m, particles and walls (L1089)
DAS_2D_PARTICLE_STIFFNESS = 1.0e7  # N/m per m of thickness, particles and walls (L1033)
DAS_3D_VOID_RATIO = 0.45  # the 3D samples' generation (L1089)
DAS_2D_VOID_RATIO = 0.30  # the 2D samples' generation, of areas (L1033)
# Walls: soft grains must never pass through the box's mesh walls (at Hertz E = 1e7 every clump run lost grains
# through them), so walls are stiffer than grain contacts by this factor. A sub-sphere's centre crosses a wall when
# a contact force reaches k_wall r: at 10 x, 0.075 N for the Daytona clump's smallest sub-sphere (15 um), only 2.5
# times the mean contact force at 200 kPa, and force chains pushed grains out (2 of 3 Daytona runs at 200 kPa lost
# atoms); at 40 x it takes 10 times the mean. The wall contacts set the time step; the angle's sensitivity to the
# factor is on the protocol's validation page.
WALL_STIFFNESS_FACTOR = 40.0
# The platen carries the applied load through many contacts, and its servo moves it every step: at 40 x the
# platen force chattered between 2 and 4 times its target and the Daytona samples never consolidated. It keeps
# 10 x the grain contact (the servo was steady there, and held sigma within 1-2 % while shearing).
PLATEN_STIFFNESS_FACTOR = 10.0
# The quasi-2D layer's servo reads the platen force's moving mean over this many steps (servo_window_steps): read
# each step, on these soft contacts, the force chattered between nothing and 3-4 times its target and the
# saturating servo held the mean 1-3 % high in long layers at 50 kPa. Measured on table 7.1's grid
# (docs/validation/servo/): sigma within 0.5 % instead of 1.2 %, the angles within their scatter (Daytona -1.6,
# discs -0.2 degrees). 50 steps is about 0.7 of the period of the lightest grain's contact with the platen. The 3D
# box's servo reads each step's force: there it stays within 1 % of its target on spheres and about +-40 % on the
# Daytona clumps, table 7.2's means hold their targets within 0.7 %, and its Daytona grid under the moving mean
# gives the same angle (45.6 +- 4.3 against 45.4 +- 3.2 degrees).
SERVO_WINDOW_2D = 50
# Shear speed: the dissertation's "5e-3 m/step" has no physical time. The quasi-2D layer shears at an inertial
# number of 4e-3, quasi-static (mu(I) = mu_s + b I with b of order 1 adds well under a degree). The 3D box shears
# at 2e-3, from a sample prepared as for a shear at 4e-3 (its servo speed, consolidation chunks and history
# interval): table 7.2's Daytona grid sheared from the same samples at 4e-3 and 8e-3 gives the same angle, at 2e-3
# eight of its nine peaks are lower (mean 0.92 times, about 2 degrees), and at 1e-3 each peak is 0.95-1.04 times
# 2e-3's, the angle 0.2 degrees apart (docs/validation/speed/): the clumps' angle levels off at 2e-3, so that is
# the fastest shear the evidence calls quasi-static. The spheres show no trend from 2e-3 to 8e-3, nor the layer's
# fluctuating maxima from 2e-3 to 4e-3 (same page). Prepared at 8e-3, the servo's gain doubles and a 250 kPa
# Daytona sample never consolidated (same page).
INERTIAL_NUMBER = 4e-3
INERTIAL_NUMBER_3D = 2e-3
PREPARATION_INERTIAL_NUMBER = INERTIAL_NUMBER  # the 3D test's preparation (consolidation_inertial_number)
# The gap between the box halves is not stated; every material gets the same one, just below the smallest
# sub-sphere of the Daytona clumps (table 7.8: 0.049 mm across in the smallest size class of D50 0.375 mm, Cu 1.5).
GAP_MM = 0.04
# The default protocol (docs/protocols.md), each value from a committed validation. Its box and gap are for odec's
# default D50 (0.375 mm); a test of another sand scales them with its D50.
# - grain friction 0.25: 1600 spheres give 25.6 +- 0.3 degrees, the middle of the laboratory's 24.4-27 for rounded
#   particles (0.2: 24.2, 0.3: >= 26.3, 0.5: 30.7; docs/validation/calibration/);
# - inertial number 2e-3: +0.2 degrees against 1e-3 on those spheres, for half the shear steps (same page);
# - 1600 grains at the proportions of the dissertation's 800 in 4 x 4 mm (5.04 x 5.04 mm): in the size study the
#   spheres' angle at 1600 grains is 0.8 degrees above 3200, at 800 1.2 above; 800 Daytona clumps are about 5
#   degrees above 1600 (docs/validation/rev/). The box is the one a [grid] grains axis gives 1600 grains from 800
#   in 4 x 4 mm, to the last digit, so campaigns written either way have the same runs. For a sand of another
#   D50 the box (and the gap) scale with it: the same 1600 grains in 13.4 D50 x 13.4 D50;
# - the calibration's gap between the halves, 0.04 mm (one gap for every material; a much finer sand needs a
#   narrower one, and the box refuses a gap a sub-sphere could slip into).
# The quasi-2D layer takes the same grain friction, shear speed and gap (it is not calibrated on its own), and
# 1664 discs in 24 mm, the largest layer of the size study (19.3 degrees, 1.5 below the dissertation's 416 discs).
DEFAULT_FRICTION = 0.25
DEFAULT_INERTIAL_NUMBER = 2e-3
DEFAULT_GRAINS = 1600
DEFAULT_BOX_MM = 4.0 * (1600 / 800) ** (1.0 / 3)
DEFAULT_GRAINS_2D = 1664
DEFAULT_LENGTH_2D_MM = 12.0 * (1664 / 416) ** (1.0 / 2)


def series(k_a, k_b):
    """Contact stiffness of two linear springs in series (PFC's linear contact model).

    Parameters
    ----------
    k_a, k_b : float
        The two bodies' stiffnesses (N/m).

    Returns
    -------
    float
        k_a k_b / (k_a + k_b) (N/m).

    Examples
    --------
    >>> series(1e3, 1e3)  # two of chapter 7.3's balls
    500.0
    """
    return k_a * k_b / (k_a + k_b)


@dataclass(frozen=True)
class Protocol:
    """A named protocol: settings per dimension, the campaign grid it was defined with, and shear distances.

    ``settings[d]`` holds `ShearSettings` fields for the ``d``-D test;
    ``shear_mm[d]`` gives the shear displacement (mm) for (rounded, angular) grains, or is absent for the
    settings' default (a fraction of the box length).
    """

    name: str
    description: str
    settings: dict
    normal_stress_kpa: dict
    assemblies: int = 1
    shear_mm: dict = field(default_factory=dict)
    sources: tuple = ()
    # when set, the box and gap in ``settings`` are for grains of this D50 (mm) and scale with a test's own D50,
    # so every sand gets the same sample in grain units; None: they are fixed lengths (the dissertation's box)
    reference_d50_mm: float | None = None
    # ``rounded_settings[d]``: fields that spheres (3D) and discs (2D) take on top of ``settings[d]`` (clumps do not)
    rounded_settings: dict = field(default_factory=dict)

    def settings_for(self, dimension, d50_mm=None, *, rounded=False):
        """The protocol's `ShearSettings` fields for the ``dimension``-D test (a copy).

        Parameters
        ----------
        dimension : {2, 3}
        d50_mm : float, optional
            The test's median grain size (mm). With a protocol whose lengths scale (``reference_d50_mm``), the box
            and the gap are scaled by d50_mm / reference_d50_mm (rounded to 9 decimals, so the reference D50
            itself gives them unchanged); without it, they are the reference D50's.
        rounded : bool
            For spheres or discs: with the protocol's ``rounded_settings`` (the dissertation grows them in place).

        Returns
        -------
        dict

        Examples
        --------
        >>> f"{get_protocol('default').settings_for(3, d50_mm=0.1875)['box_length_mm']:.3f}"
        '2.520'
        >>> get_protocol("dissertation").settings_for(3, d50_mm=0.1875)["box_length_mm"]
        4.0
        >>> get_protocol("dissertation").settings_for(3, rounded=True)["generation_void_ratio"]
        0.45
        """
        fields = dict(self.settings.get(dimension, {}))
        if rounded:
            fields.update(self.rounded_settings.get(dimension, {}))
        if self.reference_d50_mm is not None and d50_mm is not None:
            scale = round(d50_mm / self.reference_d50_mm, 9)
            for key in _SCALED_LENGTHS:
                if key in fields:
                    fields[key] *= scale
        return fields

    def shear_settings(self, dimension=3, *, rounded=False, **fields):
        """`ShearSettings` of the protocol's ``dimension``-D test, with ``fields`` given overriding its values.

        ``ShearSettings()`` alone holds each field's bare default (grain friction 0.5, for one); a protocol is the
        documented set a test should start from.

        Parameters
        ----------
        dimension : {2, 3}
        rounded : bool
            For spheres or discs (see `settings_for`).
        **fields
            Any `ShearSettings` fields (sigma_kpa, seed, gradation, ...), as `with_given` merges them (a
            ``generation_void_ratio`` of ``SETTLE`` lets rounded grains settle).

        Returns
        -------
        ShearSettings

        Examples
        --------
        >>> settings = get_protocol("default").shear_settings(sigma_kpa=150.0)
        >>> settings.friction, settings.inertial_number, settings.grains, settings.protocol
        (0.25, 0.002, 1600, 'default')
        """
        d50 = fields["gradation"].d50_mm if "gradation" in fields else None
        return ShearSettings(**with_given(self.settings_for(dimension, d50, rounded=rounded),
                                          {"dimension": dimension, "protocol": self.name, **fields}))

    def shear_for(self, dimension, rounded):
        """Shear displacement (mm) for rounded (spheres, discs) or angular grains in the protocol's own box.

        Parameters
        ----------
        dimension : {2, 3}
        rounded : bool

        Returns
        -------
        float or None
            None: the settings' default (a fraction of the box length).
        """
        pair = self.shear_mm.get(dimension)
        if pair is None:
            return None
        return pair[0] if rounded else pair[1]

    def shear_for_box(self, dimension, rounded, length_mm):
        """The protocol's shear displacement (mm) for a box ``length_mm`` long.

        Its own box's distance, scaled so that any box is sheared the same fraction of its length.

        Parameters
        ----------
        dimension : {2, 3}
        rounded : bool
        length_mm : float
            The box length (mm).

        Returns
        -------
        float or None
            None: the settings' default.
        """
        shear = self.shear_for(dimension, rounded)
        if shear is None:
            return None
        shear *= length_mm / self.settings_for(dimension).get("box_length_mm", length_mm)
        return shear


_SCALED_LENGTHS = ("box_length_mm", "box_width_mm", "gap_mm")

# The word a user gives as generation_void_ratio (campaign [loading], --generation-void-ratio) for grains that
# settle under gravity where the protocol would grow them (the studies run before the dissertation protocol grew
# its spheres and discs keep their runs this way).
SETTLE = "settle"
_PREPARATIONS = ("generation_void_ratio", "target_void_ratio")  # two ways of preparing a sample: one at a time


def with_given(protocol_fields, given):
    """A protocol's `ShearSettings` fields with the ones a user gave winning.

    The two ways of preparing a sample exclude each other, so a given ``target_void_ratio`` replaces the
    protocol's ``generation_void_ratio`` (and the reverse), and a given ``generation_void_ratio`` of ``SETTLE``
    removes the protocol's: the grains settle under gravity.

    Parameters
    ----------
    protocol_fields : dict
        From `Protocol.settings_for`.
    given : dict
        Fields the user set (a campaign's tables, command-line options).

    Returns
    -------
    dict
        Fields for `ShearSettings` (``SETTLE`` turned into None).

    Examples
    --------
    >>> das = get_protocol("dissertation").settings_for(3, rounded=True)
    >>> with_given(das, {})["generation_void_ratio"]
    0.45
    >>> "generation_void_ratio" in with_given(das, {"target_void_ratio": 0.6})
    False
    >>> with_given(das, {"generation_void_ratio": SETTLE})["generation_void_ratio"] is None
    True
    """
    fields = dict(protocol_fields)
    if any(given.get(name) is not None for name in _PREPARATIONS):
        for name in _PREPARATIONS:
            fields.pop(name, None)
    fields.update(given)
    if fields.get("generation_void_ratio") == SETTLE:
        fields["generation_void_ratio"] = None
    return fields

# the dissertation keeps the vertical force constant (L1041, L1097): stresses are forces over the nominal area
_COMMON = {"normal_load": "force", "friction": 0.5, "density": 2500.0, "restitution": 0.5,
           "inertial_number": INERTIAL_NUMBER, "wall_friction": 0.0}

def _das_linear(particle_stiffness):
    """The dissertation's linear contacts from its particle (and wall) stiffness: springs in series between grains,
    walls and platen stiffer by their factors; with the settings shared by its 2D and 3D tests."""
    contact = series(particle_stiffness, particle_stiffness)
    return {**_COMMON, "contact_model": "hooke/stiffness", "stiffness_n_per_m": contact,
            "wall_stiffness_n_per_m": WALL_STIFFNESS_FACTOR * contact,
            "platen_stiffness_n_per_m": PLATEN_STIFFNESS_FACTOR * contact,
            "preparation_friction": 0.5, "timestep_fraction": 0.2, "gap_mm": GAP_MM}


PROTOCOLS = {
    "default": Protocol(
        name="default",
        description="odec's default: Hertz contacts (E = 1e8 Pa), grain friction 0.25 (calibrated on rounded "
                    "particles), inertial number 2e-3, 1600 grains in 5.04 x 5.04 mm (3D) or 1664 discs in 24 mm "
                    "(2D), gap 0.04 mm (box and gap for D50 0.375 mm, scaled with a sand's D50), constant normal "
                    "stress on the shear plane, sheared 0.4 of the box length, three assemblies",
        settings={
            3: {"friction": DEFAULT_FRICTION, "inertial_number": DEFAULT_INERTIAL_NUMBER, "grains": DEFAULT_GRAINS,
                "box_length_mm": DEFAULT_BOX_MM, "box_width_mm": DEFAULT_BOX_MM, "gap_mm": GAP_MM},
            2: {"friction": DEFAULT_FRICTION, "inertial_number": DEFAULT_INERTIAL_NUMBER,
                "grains": DEFAULT_GRAINS_2D, "box_length_mm": DEFAULT_LENGTH_2D_MM, "gap_mm": GAP_MM},
        },
        reference_d50_mm=DEFAULT_D50_MM,
        normal_stress_kpa={3: (150.0, 200.0, 250.0), 2: (50.0, 100.0, 150.0, 200.0)},
        assemblies=3,
    ),
    "dissertation": Protocol(
        name="dissertation",
        description="Das, chapter 7: linear contacts (PFC's kn = ks = 1e3 N/m in 3D, 1e7 N/m per m in 2D), "
                    "friction 0.5, 800 grains in 4 x 4 mm (3D) and 416 discs in 12 mm (2D), D50 0.375 mm, "
                    "spheres and discs grown in place at e = 0.45 (3D) and 0.30 (2D), clumps settled, "
                    "constant vertical force, sheared at an inertial number of 2e-3 (3D, from samples prepared as "
                    "at 4e-3) and 4e-3 (2D), three assemblies",
        settings={
            # clumps settle at the test's friction (LIGGGHTS cannot grow multisphere bodies in place): packing
            # with the test's friction gives the loosest random packing of this pluviation
            3: {**_das_linear(DAS_3D_PARTICLE_STIFFNESS), "grains": 800, "box_length_mm": 4.0, "box_width_mm": 4.0,
                "inertial_number": INERTIAL_NUMBER_3D,
                "consolidation_inertial_number": PREPARATION_INERTIAL_NUMBER},
            2: {**_das_linear(DAS_2D_PARTICLE_STIFFNESS), "stiffness_per_layer_width": True,
                "grains": 416, "box_length_mm": 12.0, "servo_window_steps": SERVO_WINDOW_2D},
        },
        # spheres and discs are generated as Das generated them, grown in place at his void ratios (L1089: e = 0.45
        # in 3D; L1033: 0.30 in 2D); docs/validation/generation/ measures it against settling
        rounded_settings={3: {"generation_void_ratio": DAS_3D_VOID_RATIO},
                          2: {"generation_void_ratio": DAS_2D_VOID_RATIO}},
        normal_stress_kpa={3: (150.0, 200.0, 250.0), 2: (50.0, 100.0, 150.0, 200.0)},
        assemblies=3,
        # shear displacement (rounded, angular): 3D 1.6 mm spheres / 2.1 mm Daytona (L1099), 2D 2.8 / 3.0 mm
        shear_mm={3: (1.6, 2.1), 2: (2.8, 3.0)},
        sources=("chapter 7.2 (2D): L1033, L1041, L1073", "chapter 7.3 (3D): L1085-1101, tables 7.2-7.3"),
    ),
}


def get_protocol(name):
    """The `Protocol` called ``name``.

    Parameters
    ----------
    name : str
        ``"default"`` or ``"dissertation"``.

    Returns
    -------
    Protocol

    Raises
    ------
    InputError
        For an unknown name, listing the known ones.

    Examples
    --------
    >>> protocol = get_protocol("dissertation")
    >>> protocol.assemblies, protocol.shear_mm[3]
    (3, (1.6, 2.1))
    >>> get_protocol("pfc")
    Traceback (most recent call last):
    ...
    odec.errors.InputError: unknown shear protocol 'pfc'; known: default, dissertation
    """
    try:
        return PROTOCOLS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown shear protocol {name!r}; known: {', '.join(sorted(PROTOCOLS))}") from None
