"""A campaign file (TOML): materials x normal stresses x assemblies x dimensions, with box, contact and execution
settings, validated on load. Every error names the file, the key path and what is allowed.

    [campaign]   name (required), description, output (folder; default odec-campaigns/NAME),
                 protocol ("default" or "dissertation": the defaults of every other table, odec.shear.protocols)
    [[material]] name (required); one of: particles ("spheres": spheres in 3D, discs in 2D),
                 sample (a shape-library sample; with shapes, coverage), clump_3d / clump_2d (built-in clump keys
                 or multisphere files relative to the campaign file; beside a sample, the clump its grains take in
                 that dimension instead of the library's); dissertation (row of table 7.3 to compare)
    [grid]       normal_stress_kpa (list), assemblies (seeds first_seed ...), first_seed, dimensions ([2], [3], [2, 3])
    [box]        3D box: grains, length_mm, width_mm, shear_mm, gap_mm (one gap for every material; default: the
                 narrowest of the materials' default gaps)
    [box_2d]     quasi-2D box: grains, length_mm, shear_mm, gap_mm (default: the protocol's, else [box]'s)
    [gradation]  d50_mm and cu (and classes), or sizes_mm and fractions, or sample (a library sample whose
                 recorded D50 and Cu every material then takes; with classes); default D50 0.375 mm, Cu 1.5
    [contact]    friction, preparation_friction, wall_friction, density, youngs_modulus_pa, poisson_ratio,
                 restitution, model, stiffness_n_per_m, wall_stiffness_n_per_m, platen_stiffness_n_per_m,
                 stiffness_per_layer_width
    [numerics]   timestep_fraction, inertial_number, consolidation_inertial_number, shear_timestep_fraction,
                 servo_window_steps, history_rows
    [loading]    normal_load ("stress": sigma held on the shrinking shear plane; "force": the constant vertical
                 force sigma L W, stresses over the nominal area), target_void_ratio, generation_void_ratio
                 ("settle": spheres and discs settle where the protocol would grow them), stop_after_peak,
                 settle_until_rest
                 (the keys of [contact], [numerics] and [loading], and every setting's range, come from the
                 settings' schema, odec.shear.settings)
    [execution]  executor ("local" or "slurm"), workers (0: one per core), timeout_s, library (file)
    [execution.slurm] partition, time_min, mem_gb, cpus_per_task
"""

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..shear.gradation import DEFAULT_CU, DEFAULT_D50_MM, Gradation
from ..shear.settings import SETTINGS, settings_in_table
from ..validation import no_control_characters
from ..shear.protocols import PROTOCOLS, SETTLE, get_protocol, with_given
from ..library.store import check_sample_name, open_library
from ..clumps.builtin import BUILTIN_CLUMPS

EXECUTORS = ("local", "slurm")
DISSERTATION_ROWS = ("Daytona Beach sand", "Rounded particles")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


@dataclass(frozen=True)
class Material:
    name: str
    particles: str | None = None
    sample: str | None = None
    shapes: int = 8
    coverage: float | None = None
    clump_3d: str | None = None
    clump_2d: str | None = None
    dissertation: str | None = None

    def dimensions(self):
        """The dimensions this material can run in: both for spheres/discs and library samples, else those of its clumps.

        Returns
        -------
        tuple of int
        """
        if self.particles or self.sample:
            return (2, 3)
        return tuple(d for d, c in ((2, self.clump_2d), (3, self.clump_3d)) if c)


@dataclass(frozen=True)
class Campaign:
    """A validated campaign. ``base`` is the campaign file's folder (relative clump files are found from it)."""

    name: str
    source: Path
    description: str
    output: Path
    materials: tuple
    normal_stress_kpa: tuple
    assemblies: int
    first_seed: int
    dimensions: tuple
    box: dict
    box_2d: dict
    gradation: dict
    contact: dict  # the [contact] keys the file gives; the protocol supplies the others per dimension
    numerics: dict  # likewise for [numerics]
    executor: str
    workers: int
    timeout_s: float | None
    library: str | None
    slurm: dict = field(default_factory=dict)
    text: str = ""
    protocol: str = "default"
    loading: dict = field(default_factory=dict)
    grain_counts: tuple = ()  # [grid] grains: a sample-size axis (empty: the [box] / [box_2d] sample alone)

    def settings_fields(self, dimension, *, rounded=False):
        """`ShearSettings` fields of a ``dimension``-D run: the protocol's, then the file's [contact], [numerics] and
        [loading] keys (the sample's size comes from [box] / [box_2d]).

        Parameters
        ----------
        dimension : {2, 3}
        rounded : bool
            For spheres or discs, which take the protocol's settings for rounded grains (its generation), unless
            [loading] prepares them otherwise (``odec.shear.protocols.with_given``).

        Returns
        -------
        dict
        """

        fields = get_protocol(self.protocol).settings_for(dimension, rounded=rounded)
        for key in ("grains", "box_length_mm", "box_width_mm", "gap_mm"):  # these come from [box] / [box_2d]
            fields.pop(key, None)
        return with_given(fields, {**self.contact, **self.numerics, **self.loading})

    @property
    def base(self):
        return self.source.parent

    def samples(self, dimension):
        """The ``dimension``-D samples of the grid.

        Without a ``[grid] grains`` axis, the ``[box]`` (3D) or ``[box_2d]`` sample alone. With it, each count n
        keeps the sample's proportions (length : width : height): the 3D box is scaled by (n / N)^(1/3), the
        quasi-2D length by (n / N)^(1/2) (N the box's own ``grains``; the height follows from the grains), and a
        shear distance given for the box scales with its length, so every size is sheared the same fraction of
        its length.

        Parameters
        ----------
        dimension : {2, 3}

        Returns
        -------
        list of tuple
            (grains, box length mm, box width mm, shear mm or None) per sample size.
        """
        box = self.box if dimension == 3 else self.box_2d
        counts = self.grain_counts or (box["grains"],)
        out = []
        for n in counts:
            scale = (n / box["grains"]) ** (1.0 / dimension)
            shear = None if box["shear_mm"] is None else box["shear_mm"] * scale
            out.append((n, box["length_mm"] * scale, self.box["width_mm"] * (scale if dimension == 3 else 1.0),
                        shear))
        return out


# the [box] / [box_2d] keys and the ShearSettings fields whose schema (unit, range) they follow
_BOX_SETTINGS = {"grains": SETTINGS["grains"], "length_mm": SETTINGS["box_length_mm"],
                 "width_mm": SETTINGS["box_width_mm"], "shear_mm": SETTINGS["shear_displacement_mm"],
                 "gap_mm": SETTINGS["gap_mm"]}


class _Reader:
    """Typed access to one TOML table, collecting the key path for messages."""

    def __init__(self, source, path, table):
        self.source, self.path, self.table = source, path, table
        if not isinstance(table, dict):
            self.fail(f"must be a table, got {type(table).__name__}")

    def where(self, key=None):
        return f"[{self.path}]" + (f".{key}" if key else "")

    def fail(self, message, key=None):
        raise InputError(f"campaign {str(self.source)!r}: {self.where(key)}: {message}")

    def allow(self, keys):
        unknown = sorted(set(self.table) - set(keys))
        if unknown:
            self.fail(f"unknown key {unknown[0]!r}; allowed: {', '.join(sorted(keys))}")

    def get(self, key, kind, default=None, *, low=None, high=None, choices=None, required=False):
        if key not in self.table:
            if required:
                self.fail("is required", key)
            return default
        value = self.table[key]
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                self.fail(f"must be a number, got {value!r}", key)
            value = float(value)
            if value != value or value in (float("inf"), float("-inf")):
                self.fail(f"must be finite, got {value!r}", key)
        elif kind is int:
            if isinstance(value, bool) or not isinstance(value, int):
                self.fail(f"must be a whole number, got {value!r}", key)
        elif kind is str:
            if not isinstance(value, str):
                self.fail(f"must be a string, got {value!r}", key)
            try:
                no_control_characters(key, value)
            except InputError:
                self.fail(f"holds a control character: {value!r}", key)
        elif kind is bool:
            if not isinstance(value, bool):
                self.fail(f"must be true or false, got {value!r}", key)
        elif kind is list:
            if not isinstance(value, list) or not value:
                self.fail(f"must be a non-empty list, got {value!r}", key)
        if low is not None and value < low:
            self.fail(f"must be >= {low}, got {value!r}", key)
        if high is not None and value > high:
            self.fail(f"must be <= {high}, got {value!r}", key)
        if choices is not None and value not in choices:
            self.fail(f"must be one of {', '.join(map(repr, choices))}, got {value!r}", key)
        return value

    def numbers(self, key, *, low=0.0, required=False, kind=float):
        values = self.get(key, list, required=required)
        if values is None:
            return None
        out = []
        for k, value in enumerate(values):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or (kind is int and
                                                                                 not isinstance(value, int)):
                self.fail(f"item {k + 1} must be a {'whole ' if kind is int else ''}number, got {value!r}", key)
            if not value == value or value <= low:
                self.fail(f"item {k + 1} must be > {low:g}, got {value!r}", key)
            out.append(kind(value))
        return tuple(out)


def _read_setting(reader, key, setting, default=None):
    """``reader``'s ``key``, checked against the ShearSettings schema ``setting`` (kind, range, choices)."""
    value = reader.get(key, setting.kind, default, low=setting.low, high=setting.high,
                       choices=setting.choices or None)
    if key in reader.table and setting.above is not None and value <= setting.above:
        reader.fail(f"must be > {setting.above:g}, got {value!r}", key)
    return value


def _settings_table(source, table, data):
    """A [contact], [numerics] or [loading] table as ShearSettings fields: only the keys the file gives (the
    protocol supplies the others), each checked against its schema (odec.shear.settings); generation_void_ratio
    also takes "settle" (odec.shear.protocols.SETTLE)."""
    allowed = settings_in_table(table)
    reader = _Reader(source, table, data.get(table, {}))
    reader.allow(tuple(allowed))
    generation = reader.table.get("generation_void_ratio")
    if isinstance(generation, str) and generation != SETTLE:
        reader.fail(f"must be a void ratio or {SETTLE!r}, got {generation!r}", "generation_void_ratio")
    return {setting.name: SETTLE if setting.name == "generation_void_ratio" and reader.table[key] == SETTLE
            else _read_setting(reader, key, setting) for key, setting in allowed.items() if key in reader.table}


def _material(source, k, table, base):
    r = _Reader(source, f"material #{k + 1}", table)
    r.allow(("name", "particles", "sample", "shapes", "coverage", "clump_3d", "clump_2d", "dissertation"))
    name = r.get("name", str, required=True)
    if not _NAME.match(name):
        r.fail("must be 1-64 letters, digits, '.', '_' or '-' (it names folders and files), starting with a letter "
               f"or digit; got {name!r}", "name")
    kinds = [key for key in ("particles", "sample") if key in table]
    clumps = [key for key in ("clump_3d", "clump_2d") if key in table]
    if len(kinds) + bool(clumps) != 1 and kinds != ["sample"]:
        r.fail("give exactly one of: particles, sample, or clump_3d / clump_2d (a sample may take clump_3d or "
               "clump_2d for one dimension)")
    if kinds == ["sample"] and len(clumps) == 2:
        r.fail("a sample with both clump_3d and clump_2d takes nothing from the library; give the clumps alone")
    particles = r.get("particles", str, choices=("spheres", "discs"))
    sample = r.get("sample", str)
    if sample is not None:
        try:
            check_sample_name(sample)
        except InputError as error:
            r.fail(str(error), "sample")
    coverage = r.get("coverage", float, low=0.05, high=1.0)
    shapes = r.get("shapes", int, 8, low=1, high=64)
    if (coverage is not None or "shapes" in table) and sample is None:
        r.fail("shapes and coverage go with a library sample")
    found = {}
    for key in clumps:
        spec = r.get(key, str)

        if spec not in BUILTIN_CLUMPS:
            path = (base / spec).resolve()
            if not path.is_file():
                r.fail(f"{spec!r} is neither a built-in clump ({', '.join(sorted(BUILTIN_CLUMPS))}) nor a file "
                       f"next to the campaign", key)
            spec = str(path)
        elif BUILTIN_CLUMPS[spec].dimension != int(key[-2]):
            r.fail(f"{spec!r} is a {BUILTIN_CLUMPS[spec].dimension}D clump", key)
        found[key] = spec
    dissertation = r.get("dissertation", str, choices=DISSERTATION_ROWS)
    return Material(name, "spheres" if particles else None, sample, shapes, coverage, found.get("clump_3d"),
                    found.get("clump_2d"), dissertation)


def _box(source, path, table, defaults, *, planar):
    r = _Reader(source, path, table)
    keys = ("grains", "length_mm", "shear_mm", "gap_mm") + (() if planar else ("width_mm",))
    r.allow(keys)
    box = dict(defaults)
    for key in keys:
        box[key] = _read_setting(r, key, _BOX_SETTINGS[key], box.get(key))
    return box


def gradation_from_table(table):
    """The `Gradation` a campaign's ``[gradation]`` table gives (as `Campaign.gradation` holds it): sizes and mass
    fractions, or D50, Cu and classes.

    Parameters
    ----------
    table : dict
        ``{"sizes_mm": [...], "fractions": [...]}`` or ``{"d50_mm": ..., "cu": ..., "classes": ...}`` (mm).

    Returns
    -------
    Gradation

    Raises
    ------
    InputError
        For sizes or fractions that make no gradation.

    Examples
    --------
    >>> f"{gradation_from_table({'sizes_mm': [0.2, 0.4], 'fractions': [0.5, 0.5]}).d50_mm:.3f}"
    '0.283'
    >>> len(gradation_from_table({"d50_mm": 0.375, "cu": 1.5, "classes": 5}).sizes_mm)
    5
    """
    if "sizes_mm" in table:
        return Gradation.from_sizes(table["sizes_mm"], table["fractions"])
    return Gradation.from_d50_cu(table["d50_mm"], table["cu"], classes=table["classes"])


def _recorded_gradation(reader, name, library_path):
    """The recorded (D50 mm, Cu) of library sample ``name``, for ``[gradation] sample``; fails naming the key when
    the library has no such sample or it records no gradation."""
    try:
        check_sample_name(name)
        with open_library(library_path, write=False) as library:
            row = library.sample(name)
    except InputError as error:
        reader.fail(str(error), "sample")
    if row["d50_mm"] is None or row["cu"] is None:
        reader.fail(f"library sample {row['name']!r} has no recorded D50 and Cu; give d50_mm and cu", "sample")
    return float(row["d50_mm"]), float(row["cu"])


def load_campaign(path, *, output=None):
    r"""Read and validate the campaign file at ``path``.

    Parameters
    ----------
    path : str or path
        A TOML file (docs/campaigns.md).
    output : str or path, optional
        Overrides the file's output folder.

    Returns
    -------
    Campaign

    Raises
    ------
    InputError
        Naming the file, the table and the key: unreadable, not TOML, an unknown key, a value of the wrong kind or
        out of range, or text with control characters.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tiny.toml"
    >>> _ = path.write_text('[campaign]\nname = "tiny"\n[[material]]\nname = "rounded"\nparticles = "spheres"\n'
    ...                     '[grid]\nnormal_stress_kpa = [100, 200]\nassemblies = 2\n')
    >>> campaign = load_campaign(path)
    >>> campaign.name, campaign.normal_stress_kpa, campaign.assemblies
    ('tiny', (100.0, 200.0), 2)
    >>> _ = path.write_text('[campaign]\nname = "tiny"\nworkers = 2\n')
    >>> load_campaign(path)
    Traceback (most recent call last):
    ...
    odec.errors.InputError: campaign '...tiny.toml': [campaign]: unknown key 'workers'; allowed: ...
    """
    source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"campaign {str(source)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read campaign {str(source)!r}: {error}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"campaign {str(source)!r} is not valid TOML: {error}") from None
    return campaign_from_dict(data, source.resolve(), output=output, text=text)


def campaign_from_dict(data, source, *, output=None, text=""):
    """A validated `Campaign` from a campaign file's parsed TOML.

    Parameters
    ----------
    data : dict
        The parsed file.
    source : path
        The file, for messages and relative clump paths.
    output : str or path, optional
        Overrides the file's output folder.
    text : str, optional
        The file's text, kept in the campaign's record.

    Returns
    -------
    Campaign

    Raises
    ------
    InputError
        As `load_campaign`.
    """
    source = Path(source)
    top = _Reader(source, "top level", data)
    top.allow(("campaign", "material", "grid", "box", "box_2d", "gradation", "contact", "numerics", "loading",
               "execution"))
    head = _Reader(source, "campaign", data.get("campaign", {}))
    head.allow(("name", "description", "output", "protocol"))
    name = head.get("name", str, required=True)
    if not _NAME.match(name):
        head.fail(f"must be 1-64 letters, digits, '.', '_' or '-', got {name!r}", "name")
    description = head.get("description", str, "")
    out = head.get("output", str, f"odec-campaigns/{name}")
    if ".." in Path(out).parts:
        head.fail(f"may not climb out with '..': {out!r}", "output")
    output = Path(output) if output is not None else Path(out)

    protocol = PROTOCOLS[head.get("protocol", str, "default", choices=tuple(sorted(PROTOCOLS)))]
    materials_data = data.get("material")
    if not isinstance(materials_data, list) or not materials_data:
        top.fail("needs at least one [[material]] table")
    materials = tuple(_material(source, k, m, source.parent) for k, m in enumerate(materials_data))
    names = [m.name for m in materials]
    if len(set(names)) != len(names):
        top.fail(f"material names must differ: {names}")

    grid = _Reader(source, "grid", data.get("grid", {}))
    grid.allow(("normal_stress_kpa", "assemblies", "first_seed", "dimensions", "grains"))
    dims = grid.numbers("dimensions", low=0, kind=int) or (3,)
    if not set(dims) <= {2, 3} or len(set(dims)) != len(dims):
        grid.fail(f"must hold 2 and/or 3, got {list(dims)}", "dimensions")
    default_sigmas = protocol.normal_stress_kpa.get(dims[0]) if protocol.name != "default" else None
    sigmas = grid.numbers("normal_stress_kpa", required=default_sigmas is None) or default_sigmas
    if len(set(sigmas)) != len(sigmas):
        grid.fail(f"normal stresses must differ: {list(sigmas)}", "normal_stress_kpa")
    assemblies = grid.get("assemblies", int, protocol.assemblies, low=1, high=1000)
    first_seed = grid.get("first_seed", int, 1, low=0, high=10 ** 9)
    grain_counts = grid.numbers("grains", low=1, kind=int) or ()
    if len(set(grain_counts)) != len(grain_counts):
        grid.fail(f"grain counts must differ: {list(grain_counts)}", "grains")
    if any(n > 1_000_000 for n in grain_counts):
        grid.fail(f"grain counts must be at most 1000000, got {max(grain_counts)}", "grains")
    for m in materials:
        if not set(m.dimensions()) & set(dims):
            top.fail(f"material {m.name!r} runs in {list(m.dimensions())}D only, the grid asks for {list(dims)}D")

    e = _Reader(source, "execution", data.get("execution", {}))
    e.allow(("executor", "workers", "timeout_s", "library", "slurm"))
    executor = e.get("executor", str, "local", choices=EXECUTORS)
    workers = e.get("workers", int, 0, low=0, high=4096)
    timeout = e.get("timeout_s", float, None, low=1.0)
    library = e.get("library", str)

    g = _Reader(source, "gradation", data.get("gradation", {}))
    g.allow(("d50_mm", "cu", "classes", "sizes_mm", "fractions", "sample"))
    own = g.get("sample", str)
    if own is not None:
        given = [k for k in ("d50_mm", "cu", "sizes_mm", "fractions") if k in data.get("gradation", {})]
        if given:
            g.fail(f"sample takes the library sample's own D50 and Cu; do not give {', '.join(given)} with it",
                   "sample")
        d50_mm, cu = _recorded_gradation(g, own, library and str(source.parent / library))
    else:
        d50_mm = g.get("d50_mm", float, DEFAULT_D50_MM, low=1e-4, high=100.0)
        cu = g.get("cu", float, DEFAULT_CU, low=1.0, high=100.0)
    sizes, fractions = g.numbers("sizes_mm"), g.numbers("fractions")
    if (sizes is None) != (fractions is None) or (sizes is not None and len(sizes) != len(fractions)):
        g.fail("sizes_mm and fractions go together, one fraction per size")
    if sizes is not None and any(k in data.get("gradation", {}) for k in ("d50_mm", "cu", "classes")):
        g.fail("give d50_mm/cu/classes or sizes_mm/fractions, not both")
    gradation = ({"sizes_mm": sizes, "fractions": fractions} if sizes is not None else
                 {"d50_mm": d50_mm, "cu": cu, "classes": g.get("classes", int, 5, low=1, high=50)})
    # a protocol whose box and gap scale with the grains' D50 sizes them for this campaign's gradation
    try:
        d50 = gradation_from_table(gradation).d50_mm
    except InputError as error:
        g.fail(str(error))
    p3, p2 = protocol.settings_for(3, d50), protocol.settings_for(2, d50)
    box = _box(source, "box", data.get("box", {}), {"grains": p3.get("grains", 800),
                                                     "length_mm": p3.get("box_length_mm", 4.0),
                                                     "width_mm": p3.get("box_width_mm", 4.0),
                                                     "shear_mm": None, "gap_mm": None}, planar=False)
    planar_defaults = ({"grains": p2["grains"], "length_mm": p2["box_length_mm"], "shear_mm": None, "gap_mm": None}
                       if "grains" in p2 else {k: v for k, v in box.items() if k != "width_mm"})
    box_2d = _box(source, "box_2d", data.get("box_2d", {}), planar_defaults, planar=True)

    contact = _settings_table(source, "contact", data)
    numerics = _settings_table(source, "numerics", data)
    loading = _settings_table(source, "loading", data)
    s = _Reader(source, "execution.slurm", data.get("execution", {}).get("slurm", {}))
    s.allow(("partition", "time_min", "mem_gb", "cpus_per_task"))
    slurm = {"partition": s.get("partition", str), "time_min": s.get("time_min", int, 60, low=1, high=60 * 24 * 30),
             "mem_gb": s.get("mem_gb", float, 2.0, low=0.01, high=10_000.0),
             "cpus_per_task": s.get("cpus_per_task", int, 1, low=1, high=1024)}
    if slurm["partition"] is not None and not _NAME.match(slurm["partition"]):
        s.fail(f"must be a SLURM partition name (letters, digits, '.', '_', '-'), got {slurm['partition']!r}",
               "partition")
    return Campaign(name, source, description, output, materials, sigmas, assemblies, first_seed, dims, box, box_2d,
                    gradation, contact, numerics, executor, workers, timeout, library, slurm, text, protocol.name,
                    loading, tuple(sorted(grain_counts)))
