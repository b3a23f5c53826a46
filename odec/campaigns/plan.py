"""From a campaign to its runs: one per material, dimension, sample size, normal stress and assembly, each keyed by a
hash of its settings and of every file LIGGGHTS reads (`odec.shear.setup.run_key`), so editing the campaign
changes the keys of exactly the runs it changes."""

import fnmatch
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..shear.gradation import gradation_statement
from .spec import gradation_from_table
from ..shear.setup import GrainShape, ShearSettings, default_gap_mm, run_key
from ..shear.protocols import get_protocol
from ..shear.run import load_shape
from ..library.assembly import draw_assembly
from ..library.store import open_library


@dataclass(frozen=True)
class PlannedRun:
    key: str
    label: str
    material: str
    dimension: int
    sigma_kpa: float
    assembly: int  # 1..assemblies
    seed: int
    settings: ShearSettings
    shape: object  # GrainShape or GrainMixture
    source_clump_text: str | None
    note: str = ""

    @property
    def grains(self):
        return self.settings.grains

    def describe(self):
        """The run as a plain dict for tables and ``plan.json``: key, label, material, dimension, grains, stress,
        assembly, seed, shape name and note.

        Returns
        -------
        dict
        """
        return {"key": self.key, "label": self.label, "material": self.material, "dimension": self.dimension,
                "grains": self.grains, "sigma_kpa": self.sigma_kpa, "assembly": self.assembly, "seed": self.seed,
                "shape": self.shape.name, "note": self.note}


def campaign_gradation(campaign):
    r"""The gradation of a campaign's tests: its ``[gradation]`` table as d50 and Cu, or as sizes and mass fractions.

    Parameters
    ----------
    campaign : Campaign

    Returns
    -------
    Gradation

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.campaigns.spec import load_campaign
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tiny.toml"
    >>> _ = path.write_text('[campaign]\nname = "tiny"\n[[material]]\nname = "rounded"\nparticles = "spheres"\n'
    ...                     '[grid]\nnormal_stress_kpa = [100, 200]\n[gradation]\nd50_mm = 0.375\ncu = 1.5\n')
    >>> gradation = campaign_gradation(load_campaign(path, output=path.parent / "out"))
    >>> f"{gradation.d50_mm:.3f} mm, {len(gradation.sizes_mm)} classes"
    '0.375 mm, 5 classes'
    """
    return gradation_from_table(campaign.gradation)


def _settings(campaign, dimension, sigma, seed, gradation, sample, *, rounded, gap_mm):
    grains, length_mm, width_mm, shear = sample
    if shear is None:  # the protocol's distance is for its own box: other boxes shear the same fraction
        shear = get_protocol(campaign.protocol).shear_for_box(dimension, rounded, length_mm)
    try:
        return ShearSettings(
            sigma_kpa=float(sigma), grains=grains, seed=int(seed), gradation=gradation,
            box_length_mm=float(length_mm), box_width_mm=float(width_mm),
            shear_displacement_mm=None if shear is None else float(shear), gap_mm=gap_mm,
            dimension=dimension, protocol=campaign.protocol, **campaign.settings_fields(dimension, rounded=rounded))
    except InputError as error:
        section = "box" if dimension == 3 else "box_2d"
        raise InputError(f"campaign {str(campaign.source)!r}: the settings of [{section}], [gradation], [contact] "
                         f"and [numerics] make no valid {dimension}D test: {error}") from None


def common_gap_mm(campaign, dimension, shapes, gradation):
    """One gap (mm) between the box halves for every material of a ``dimension``-D campaign.

    The file's ``gap_mm``, else the protocol's, else the narrowest of the materials' default gaps, so that the
    materials are compared in the same box.

    Parameters
    ----------
    campaign : Campaign
    dimension : {2, 3}
    shapes : list of GrainShape or GrainMixture
        The materials' shapes.
    gradation : Gradation

    Returns
    -------
    float
        The gap (mm).
    """

    box = campaign.box if dimension == 3 else campaign.box_2d
    if box.get("gap_mm") is not None:
        return float(box["gap_mm"])
    protocol_gap = get_protocol(campaign.protocol).settings_for(dimension, gradation.d50_mm).get("gap_mm")
    if protocol_gap is not None:
        return float(protocol_gap)
    probe = _settings(campaign, dimension, campaign.normal_stress_kpa[0], campaign.first_seed, gradation,
                      campaign.samples(dimension)[-1], rounded=True, gap_mm=None)
    return min(default_gap_mm(probe, shape) for shape in shapes)


def _shapes(campaign, material, dimension, seeds, gradation, library):
    """{seed: (shape, source clump text, note)} of one material in one dimension."""

    if material.particles:
        shape = GrainShape.disc() if dimension == 2 else GrainShape.sphere()
        return {seed: (shape, None, "") for seed in seeds}
    spec = material.clump_2d if dimension == 2 else material.clump_3d
    if material.sample and not spec:
        out = {}
        for seed in seeds:
            try:
                assembly = draw_assembly(library(), material.sample, len(gradation.sizes_mm), dimension=dimension,
                                         shapes=material.shapes, seed=seed, coverage=material.coverage)
            except InputError as error:
                raise InputError(f"campaign {str(campaign.source)!r}: material {material.name!r}: {error}") from None
            out[seed] = (assembly.shape, None, assembly.note)
        grading = campaign.gradation
        nominal = ((grading["d50_mm"], grading["cu"]) if "d50_mm" in grading else (gradation.d50_mm, gradation.cu))
        row = library().sample(material.sample)
        statement = gradation_statement(row, *nominal)
        if statement.startswith("the test does not use"):
            statement += f' ([gradation] sample = "{row["name"]}" gives it)'
        return {seed: (shape, text, f"{note}; {statement}") for seed, (shape, text, note) in out.items()}
    shape, text = load_shape(spec, dimension=dimension)
    note = ""
    if material.sample:  # a clump in place of the library sample's in this dimension
        note = (f"the clump {Path(spec).name} ({len(shape.radii)} spheres) in place of the library's "
                f"{material.sample} clumps")
    return {seed: (shape, text, note) for seed in seeds}


def run_label(material, dimension, sigma_kpa, assembly, grains=None):
    """A planned run's label: material, dimension, the sample's grains on a campaign with a grains axis, normal
    stress and assembly.

    Parameters
    ----------
    material : str
    dimension : int
        2 or 3.
    sigma_kpa : float
        Normal stress (kPa).
    assembly : int
        From 1.
    grains : int, optional
        Grains per sample, on a campaign with a grains axis (None: no grains token).

    Returns
    -------
    str

    Examples
    --------
    >>> run_label("daytona", 2, 50.0, 1), run_label("daytona", 2, 50, 1, grains=416)
    ('daytona-2d-50kPa-a1', 'daytona-2d-416g-50kPa-a1')
    """
    size = f"-{grains}g" if grains is not None else ""
    return f"{material}-{dimension}d{size}-{sigma_kpa:g}kPa-a{assembly}"


def plan_campaign(campaign):
    r"""Every run of ``campaign`` as a `PlannedRun`, in grid order (material, dimension, sample size, assembly, stress).

    Parameters
    ----------
    campaign : Campaign

    Returns
    -------
    list of PlannedRun
        Each with its key, label, settings, shape and seed.

    Raises
    ------
    InputError
        For a material the library or a clump file cannot give, settings out of range, or two runs that would be
        identical.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.campaigns.spec import load_campaign
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tiny.toml"
    >>> _ = path.write_text('[campaign]\nname = "tiny"\n[[material]]\nname = "rounded"\nparticles = "spheres"\n'
    ...                     '[grid]\nnormal_stress_kpa = [100, 200]\nassemblies = 2\ndimensions = [3]\n')
    >>> [run.label for run in plan_campaign(load_campaign(path, output=path.parent / "out"))]
    ['rounded-3d-100kPa-a1', 'rounded-3d-200kPa-a1', 'rounded-3d-100kPa-a2', 'rounded-3d-200kPa-a2']
    """
    gradation = campaign_gradation(campaign)
    seeds = [campaign.first_seed + k for k in range(campaign.assemblies)]
    opened = {}

    def library():
        if "lib" not in opened:
            opened["lib"] = open_library(campaign.library and str(campaign.base / campaign.library), write=False)
        return opened["lib"]

    runs = []
    try:
        material_shapes = {}
        for material in campaign.materials:
            for dimension in campaign.dimensions:
                if dimension in material.dimensions():
                    material_shapes[material.name, dimension] = _shapes(
                        campaign, material, dimension, seeds, gradation, library)
        gaps = {dimension: common_gap_mm(campaign, dimension, [shape for (_, d), by_seed in material_shapes.items()
                                                               if d == dimension
                                                               for shape, _, _ in by_seed.values()], gradation)
                for dimension in campaign.dimensions if any(d == dimension for _, d in material_shapes)}
        for material in campaign.materials:
            for dimension in campaign.dimensions:
                if dimension not in material.dimensions():
                    continue
                shapes = material_shapes[material.name, dimension]
                for sample in campaign.samples(dimension):
                    grains = sample[0] if campaign.grain_counts else None
                    for k, seed in enumerate(seeds, start=1):
                        shape, text, note = shapes[seed]
                        for sigma in campaign.normal_stress_kpa:
                            settings = _settings(campaign, dimension, sigma, seed, gradation, sample,
                                                 rounded=shape.is_sphere, gap_mm=gaps[dimension])
                            label = run_label(material.name, dimension, sigma, k, grains)
                            runs.append(PlannedRun(run_key(settings, shape), label, material.name, dimension,
                                                   float(sigma), k, seed, settings, shape, text, note))
    finally:
        if "lib" in opened:
            opened["lib"].close()
    keys = [r.key for r in runs]
    if len(set(keys)) != len(keys):
        twins = sorted({r.label for r in runs if keys.count(r.key) > 1})
        raise InputError(f"campaign {str(campaign.source)!r}: runs {', '.join(twins)} are identical (same settings "
                         f"and shapes); give materials that differ")
    return runs


def select_runs(runs, only):
    r"""The runs named in ``only`` (labels, keys, or shell-style patterns of labels such as ``*-3200g-*``), in plan
    order; all runs when ``only`` is empty.

    Parameters
    ----------
    runs : list of PlannedRun
    only : list of str

    Returns
    -------
    list of PlannedRun

    Raises
    ------
    InputError
        For an unknown name, listing the known labels.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.campaigns.spec import load_campaign
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tiny.toml"
    >>> _ = path.write_text('[campaign]\nname = "tiny"\n[[material]]\nname = "rounded"\nparticles = "spheres"\n'
    ...                     '[grid]\nnormal_stress_kpa = [100, 200]\ndimensions = [3]\n')
    >>> runs = plan_campaign(load_campaign(path, output=path.parent / "out"))
    >>> [run.label for run in select_runs(runs, ["rounded-3d-200kPa-a1"])]
    ['rounded-3d-200kPa-a1']
    >>> [run.label for run in select_runs(runs, ["rounded-3d-*kPa-a1"])]
    ['rounded-3d-100kPa-a1', 'rounded-3d-200kPa-a1']
    """
    if not only:
        return runs

    def matches(name, run):
        if any(ch in name for ch in "*?["):  # a shell-style pattern of labels, such as daytona-3d-3200g-*
            return fnmatch.fnmatchcase(run.label, name)
        return name in (run.label, run.key)

    unknown = [name for name in only if not any(matches(name, r) for r in runs)]
    if unknown:
        raise InputError(f"no run called {unknown[0]!r} in this campaign; its runs are: "
                         + ", ".join(r.label for r in runs))
    return [r for r in runs if any(matches(name, r) for name in only)]
