"""Grain shapes as DEM templates: one normalised clump (or sphere, or disc) and mixtures of several, the form in
which the shear test, the shape library and the campaigns pass grains around."""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .mass import check_spheres, union_mass_properties


@dataclass(frozen=True)
class GrainShape:
    """One grain shape, normalised: equivalent diameter 1, centre of mass at the origin.

    ``centres``/``radii`` describe the sub-spheres (one sphere of radius 0.5 for a plain sphere);
    ``inertia`` is the inertia tensor per unit density of the normalised shape (exact union, not summed spheres).
    """

    name: str
    centres: np.ndarray
    radii: np.ndarray
    inertia: np.ndarray
    is_sphere: bool
    dimension: int = 3  # 2: discs (spheres centred in the x-z plane) normalised to unit area-equivalent diameter
    volume_unit: float = math.pi / 6.0  # volume of the normalised shape
    area_unit: float = math.pi / 4.0  # 2D: area of the normalised shape in the x-z plane

    @classmethod
    def sphere(cls):
        """A sphere of unit diameter (the rounded grain of the 3D test).

        Returns
        -------
        GrainShape

        Examples
        --------
        >>> sphere = GrainShape.sphere()
        >>> sphere.is_sphere, sphere.radii.tolist(), round(sphere.volume, 4)
        (True, [0.5], 0.5236)
        """
        inertia = np.eye(3) * (np.pi / 6.0) * 0.1  # (2/5) m r^2 with m = pi/6, r = 1/2
        return cls("sphere", np.zeros((1, 3)), np.array([0.5]), inertia, True)

    @classmethod
    def disc(cls):
        """A circular grain of the quasi-2D test: a sphere of unit diameter whose centre stays in the plane.

        Returns
        -------
        GrainShape
            Of dimension 2.
        """
        inertia = np.eye(3) * (np.pi / 6.0) * 0.1
        return cls("disc", np.zeros((1, 3)), np.array([0.5]), inertia, True, dimension=2)

    @classmethod
    def from_discs(cls, name, centres_xy, radii, *, cells_across=400):
        """A 2D clump, normalised: discs (x, y, r) become spheres centred at (x, 0, y) in the x-z plane.

        The shape is scaled to unit area-equivalent diameter of the disc union (the 2D grain size), and its 3D centre
        of mass is put at the origin.

        Parameters
        ----------
        name : str
        centres_xy : (n, 2) array_like
        radii : (n,) array_like
            In any one length unit.
        cells_across : int, optional
            Grid cells across the union for its area and centre.

        Returns
        -------
        GrainShape
            Of dimension 2.

        Raises
        ------
        InputError
            For NaN, radii <= 0 or mismatched lengths.

        Examples
        --------
        >>> shape = GrainShape.from_discs("pair", [[0.0, 0.0], [1.0, 0.0]], [1.0, 1.0])
        >>> shape.dimension, round(float(shape.centres[:, 0].mean()), 6)
        (2, 0.0)
        """
        xy = np.asarray(centres_xy, dtype=float)[:, :2]
        centres3, radii = check_spheres(np.column_stack([xy[:, 0], np.zeros(len(xy)), xy[:, 1]]), radii,
                                        name=f"clump {name!r}")
        lo = (xy - radii[:, None]).min(axis=0)
        hi = (xy + radii[:, None]).max(axis=0)
        step = float((hi - lo).max()) / cells_across
        gx, gy = np.meshgrid(np.arange(lo[0], hi[0], step) + step / 2, np.arange(lo[1], hi[1], step) + step / 2,
                             indexing="ij")
        inside = np.zeros(gx.shape, dtype=bool)
        for (x, y), r in zip(xy, radii):
            inside |= (gx - x) ** 2 + (gy - y) ** 2 <= r * r
        area = inside.sum() * step * step
        scale = 1.0 / math.sqrt(4.0 * area / math.pi)
        props = union_mass_properties(centres3 * scale, radii * scale, cells_across=160)
        centred = centres3 * scale - props.centre
        centred[:, 1] = 0.0  # planar: the centre of mass lies in the plane by symmetry
        return cls(name, centred, radii * scale, props.inertia, False, dimension=2,
                   volume_unit=float(props.volume), area_unit=float(area * scale * scale))

    @classmethod
    def from_spheres(cls, name, centres, radii, *, cells_across=160):
        """A 3D clump, normalised: rescaled to unit equivalent diameter of the union, centre of mass at the origin.

        The union's volume, centre and inertia are exact to the grid (`odec.clumps.mass.union_mass_properties`), not
        the sum over overlapping spheres.

        Parameters
        ----------
        name : str
        centres : (n, 3) array_like
        radii : (n,) array_like
            In any one length unit.
        cells_across : int, optional
            Grid cells across the union.

        Returns
        -------
        GrainShape

        Raises
        ------
        InputError
            For NaN, radii <= 0 or mismatched lengths.

        Examples
        --------
        >>> shape = GrainShape.from_spheres("pair", [[0.0, 0, 0], [1.0, 0, 0]], [1.0, 1.0])
        >>> f"{shape.volume:.3f}"  # the volume of a unit sphere: the union's equivalent diameter is 1
        '0.524'
        """
        centres, radii = check_spheres(centres, radii, name=f"clump {name!r}")
        props = union_mass_properties(centres, radii, cells_across=cells_across)
        scale = 1.0 / props.equivalent_diameter
        unit = union_mass_properties((centres - props.centre) * scale, radii * scale, cells_across=cells_across)
        return cls(name, (centres - props.centre) * scale - unit.centre, radii * scale, unit.inertia, False)

    @property
    def volume(self):
        """Volume of the normalised shape (pi/6 for 3D shapes, which have unit equivalent diameter)."""
        return self.volume_unit

    @property
    def bounding_radius(self):
        return float(np.max(np.linalg.norm(self.centres, axis=1) + self.radii))

    @property
    def smallest_radius(self):
        return float(self.radii.min())

    @property
    def longest_extent(self):
        """Longest dimension of the normalised shape (per unit equivalent diameter): the largest distance between
        two points of its spheres, max |c_i - c_j| + r_i + r_j (1 for a sphere or disc)."""
        gaps = np.linalg.norm(self.centres[:, None, :] - self.centres[None, :, :], axis=-1)
        return float(np.max(gaps + self.radii[:, None] + self.radii[None, :]))

    @property
    def members(self):
        """The distinct grain shapes of an assembly: this one."""
        return (self,)

    def shares(self, n_classes):
        """The mass share of the one shape within each size class: all of it.

        Parameters
        ----------
        n_classes : int

        Returns
        -------
        (1, n_classes) ndarray
        """
        return np.ones((1, n_classes))


@dataclass(frozen=True)
class GrainMixture:
    """Several grain shapes in one assembly, e.g. clumps drawn from a library sample.

    ``class_shares[i][k]`` is the mass share of shape ``i`` within size class ``k`` of the gradation (each column
    sums to 1): equal shares draw shapes irrespective of size, a shape confined to its own class draws per size bin.
    """

    name: str
    shapes: tuple
    class_shares: tuple
    description: str = ""

    def __post_init__(self):
        if not self.shapes:
            raise InputError(f"grain mixture {self.name!r} holds no shape")
        dims = {shape.dimension for shape in self.shapes}
        if len(dims) != 1:
            raise InputError(f"grain mixture {self.name!r} mixes 2D and 3D shapes")
        shares = np.asarray(self.class_shares, dtype=float)
        if shares.ndim != 2 or shares.shape[0] != len(self.shapes) or np.any(shares < 0) or not np.allclose(
                shares.sum(axis=0), 1.0):
            raise InputError(f"grain mixture {self.name!r}: class shares must be (shapes, classes), non-negative, "
                             f"each class summing to 1")

    @property
    def members(self):
        return tuple(self.shapes)

    def shares(self, n_classes):
        """The mixture's (shapes, size classes) mass share of each shape within each size class.

        Parameters
        ----------
        n_classes : int
            Size classes of the test's gradation.

        Returns
        -------
        (shapes, n_classes) ndarray

        Raises
        ------
        InputError
            When the mixture was made for another number of size classes.
        """
        shares = np.asarray(self.class_shares, dtype=float)
        if shares.shape[1] != n_classes:
            raise InputError(f"grain mixture {self.name!r} has shares for {shares.shape[1]} size classes; the "
                             f"gradation has {n_classes}")
        return shares

    @property
    def dimension(self):
        return self.shapes[0].dimension

    @property
    def is_sphere(self):
        return False

    @property
    def centres(self):
        return np.concatenate([shape.centres for shape in self.shapes])

    @property
    def radii(self):
        return np.concatenate([shape.radii for shape in self.shapes])

    @property
    def volume(self):
        """Mean volume of the normalised shapes (pi/6 for every 3D shape)."""
        return float(np.mean([shape.volume for shape in self.shapes]))

    @property
    def area_unit(self):
        return float(np.mean([shape.area_unit for shape in self.shapes]))

    @property
    def bounding_radius(self):
        return max(shape.bounding_radius for shape in self.shapes)

    @property
    def longest_extent(self):
        return max(shape.longest_extent for shape in self.shapes)

    @property
    def smallest_radius(self):
        return min(shape.smallest_radius for shape in self.shapes)


def shape_record(shape):
    """A grain shape (or mixture) as plain JSON-ready data, exact to the last bit of every float.

    The inverse of :func:`shape_from_record`. A run folder keeps it, so the folder alone says which grains it holds.

    Parameters
    ----------
    shape : GrainShape or GrainMixture
        Normalised to unit equivalent diameter.

    Returns
    -------
    dict
        ``members``: one dict per shape (name, centres, radii, inertia, is_sphere, dimension, volume_unit,
        area_unit); ``mixture`` (name, description, class_shares) for a mixture.

    Examples
    --------
    >>> record = shape_record(GrainShape.sphere())
    >>> record["members"][0]["radii"], record["members"][0]["dimension"]
    ([0.5], 3)
    """
    def one(member):
        return {"name": member.name, "centres": np.asarray(member.centres, dtype=float).tolist(),
                "radii": np.asarray(member.radii, dtype=float).tolist(),
                "inertia": np.asarray(member.inertia, dtype=float).tolist(), "is_sphere": bool(member.is_sphere),
                "dimension": int(member.dimension), "volume_unit": float(member.volume_unit),
                "area_unit": float(member.area_unit)}

    if isinstance(shape, GrainMixture):
        return {"mixture": {"name": shape.name, "description": shape.description,
                            "class_shares": np.asarray(shape.class_shares, dtype=float).tolist()},
                "members": [one(m) for m in shape.shapes]}
    return {"members": [one(shape)]}


def shape_from_record(record):
    """The GrainShape (or GrainMixture) that :func:`shape_record` wrote.

    Parameters
    ----------
    record : dict

    Returns
    -------
    GrainShape or GrainMixture

    Raises
    ------
    InputError
        When ``record`` is not such a record.

    Examples
    --------
    >>> import json
    >>> shape = shape_from_record(json.loads(json.dumps(shape_record(GrainShape.disc()))))
    >>> shape.name, shape.dimension, shape.radii.tolist()
    ('disc', 2, [0.5])
    >>> shape_from_record({"shape": "sphere"})
    Traceback (most recent call last):
    ...
    odec.errors.InputError: not a grain-shape record: 'members'
    """
    try:
        members = tuple(GrainShape(m["name"], np.asarray(m["centres"], dtype=float), np.asarray(m["radii"], dtype=float),
                                   np.asarray(m["inertia"], dtype=float), bool(m["is_sphere"]), int(m["dimension"]),
                                   float(m["volume_unit"]), float(m["area_unit"])) for m in record["members"])
        mixture = record.get("mixture")
        if mixture is None:
            if len(members) != 1:
                raise InputError(f"a shape record without a mixture holds {len(members)} shapes")
            return members[0]
        return GrainMixture(mixture["name"], members, tuple(tuple(row) for row in mixture["class_shares"]),
                            mixture.get("description", ""))
    except (KeyError, TypeError, ValueError) as error:
        raise InputError(f"not a grain-shape record: {error}") from None
