"""The sands the dissertation tabulates, typed in as printed, each value traceable to its table.

One canonical name per sand (table 3.1's, the collection table); later tables use short or longer names, mapped by
`ALIASES`. Where two tables disagree both values are kept, each with its table (``SampleFact`` rows); the
sample's own D50/D10/Cu are table 3.1's. Red Sea Dune is the one real conflict: table 3.1 prints D50 0.900, D10
0.600, Cu 1.550, table 7.4 prints 0.44, 0.28, 1.79.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class BuiltinSample:
    name: str
    location: str
    origin_type: str  # beach, dune, river, processed, or "not stated"
    d50_mm: float
    d10_mm: float
    cu: float
    source: str
    sample_size: int | None = None  # grains needed (table 5.2)


@dataclass(frozen=True)
class SampleFact:
    """One number a table prints about a sample: ``quantity`` (e.g. "sample_size", "mean_elongation_h2")."""

    sample: str
    quantity: str
    value: float
    source: str


# Table 3.1 "Sand Samples Collected for the Study": type of sand, D50 (mm), D10 (mm), Cu, location.
_TABLE_3_1 = (
    ("US-Silica, #1 Dry", 0.270, 0.130, 2.462, "Newport, NJ"),
    ("US-Silica, Std. Melt", 0.280, 0.140, 2.286, "Newport, NJ"),
    ("Daytona Beach", 0.130, 0.080, 1.875, "Daytona Beach, FL"),
    ("Rhode Island", 0.250, 0.190, 1.421, "Rhode Island"),
    ("Nice", 0.200, 0.073, 3.014, "Var River bed, Nice, France"),
    ("Fontainebleau", 0.200, 0.110, 1.909, "Fontainebleau, France"),
    ("Loire River", 0.730, 0.520, 1.500, "Loire River bed, Orléans, France"),
    ("Hostun", 0.580, 0.410, 1.659, "Hostun, France"),
    ("Toyoura Beach", 0.200, 0.170, 1.235, "Toyoura Town, Japan"),
    ("Indian Rocks Beach", 0.220, 0.160, 1.500, "Clearwater, FL"),
    ("Belle Air Beach", 0.420, 0.182, 2.802, "Clearwater, FL"),
    ("Clearwater Beach", 0.180, 0.095, 1.947, "Clearwater, FL"),
    ("Gulf Beach", 0.220, 0.170, 1.353, "Clearwater, FL"),
    ("Madeira Beach", 0.200, 0.105, 1.952, "Clearwater, FL"),
    ("Redington Shores", 0.215, 0.140, 1.643, "Clearwater, FL"),
    ("Belmont Pier", 0.245, 0.170, 1.559, "Long Beach, CA"),
    ("Boca Grande Beach", 0.200, 0.160, 1.313, "Cartagena, Columbia"),
    ("Tecate River", 0.950, 0.760, 1.316, "Tecate, Mexico"),
    ("Oxnard", 0.800, 0.525, 1.600, "Oxnard, CA"),
    ("Arroyo Alamar", 0.900, 0.600, 1.550, "Alamar River, a tributary of Tijuana River in Tijuana"),
    ("Rincon Beach", 0.680, 0.460, 1.609, "Beaches of Rincon, Puerto Rico"),
    ("Panama Malibu Beach", 0.250, 0.180, 1.472, "Malibu Beach, Gorgona, Panama"),
    ("Michigan Dune", 0.345, 0.260, 1.385, "Michigan"),
    ("Ala Wai Surfers Beach", 1.050, 1.010, 1.054, "Ala Wai Surfers Beach, Oahu, Hawaii"),
    ("Kahala Beach", 0.700, 0.500, 1.520, "Kahala Beach, Oahu, Hawaii"),
    ("Red Sea Dune", 0.900, 0.600, 1.550, "Suez, Egypt"),
)

# Origin as the dissertation states it (chapter 5.3.1: beaches, rivers, dunes, "a manufactured crushed sand (#1
# Dry)"; table 5.2 names "Oxnard Beach Sand"; table 3.1's locations "river bed"). Others are "not stated".
_ORIGIN = {
    "US-Silica, #1 Dry": "processed", "US-Silica, Std. Melt": "processed", "Oxnard": "beach",
    "Nice": "river", "Loire River": "river", "Tecate River": "river", "Arroyo Alamar": "river",
    "Michigan Dune": "dune", "Red Sea Dune": "dune",
}

ALIASES = {
    # table 7.4 short names
    "Daytona": "Daytona Beach", "Toyoura": "Toyoura Beach", "Michigan": "Michigan Dune", "Tecate": "Tecate River",
    "#1 Dry": "US-Silica, #1 Dry", "Kahala": "Kahala Beach", "Ala Wai": "Ala Wai Surfers Beach",
    "Std. Melt": "US-Silica, Std. Melt", "Loire": "Loire River", "Rincon": "Rincon Beach", "Long Beach": "Belmont Pier",
    "Clearwater": "Clearwater Beach", "Boca Grande": "Boca Grande Beach", "Red Sea": "Red Sea Dune",
    "Panama Malibu": "Panama Malibu Beach",
    # tables 5.2 and 5.4 longer names
    "Hostun Sand": "Hostun", "US-Silica Std. Melt": "US-Silica, Std. Melt", "Boca Grande Beach Sand": "Boca Grande Beach",
    "US-Silica #1 Dry": "US-Silica, #1 Dry", "Daytona Beach Sand": "Daytona Beach", "Loire River Sand": "Loire River",
    "Toyoura Beach Sand": "Toyoura Beach", "Oxnard Beach Sand": "Oxnard", "Kahala Beach Sand": "Kahala Beach",
    "Ala Wai Beach Sand": "Ala Wai Surfers Beach", "Michigan Dune Sand": "Michigan Dune",
    "Rincon Beach Sand": "Rincon Beach", "Arroyo Alamar River Sand": "Arroyo Alamar",
    "Rhode Island Sand": "Rhode Island", "Tecate River Sand": "Tecate River", "Clearwater Beach Sand": "Clearwater Beach",
    "Red Sea Dune Sand": "Red Sea Dune", "Fontainebleau Sand": "Fontainebleau", "Long Beach Sand": "Belmont Pier",
    "Panama Malibu Beach Sand": "Panama Malibu Beach",
}

# Table 5.2 "Estimated Sample Size for Sand Samples Used in the Study" (grains needed, aspect-ratio criterion).
_TABLE_5_2 = (
    ("Hostun Sand", 110), ("US-Silica Std. Melt", 200), ("Boca Grande Beach Sand", 230), ("US-Silica #1 Dry", 150),
    ("Daytona Beach Sand", 130), ("Loire River Sand", 130), ("Toyoura Beach Sand", 90), ("Oxnard Beach Sand", 120),
    ("Kahala Beach Sand", 170), ("Ala Wai Beach Sand", 200), ("Michigan Dune Sand", 100), ("Rincon Beach Sand", 110),
    ("Arroyo Alamar River Sand", 140), ("Rhode Island Sand", 150), ("Tecate River Sand", 150),
    ("Clearwater Beach Sand", 150), ("Red Sea Dune Sand", 90), ("Fontainebleau Sand", 110), ("Long Beach Sand", 130),
    ("Panama Malibu Beach Sand", 70),
)

# Table 5.3 "Relevant Properties of Granular Materials": material, no. of particles, D50 (mm), Cu, location.
_TABLE_5_3 = (
    ("Daytona Beach", 100, 0.13, 1.87, "Florida"), ("Toyoura Beach", 90, 0.20, 1.24, "Japan"),
    ("Tecate River", 130, 0.95, 1.32, "Mexico"), ("Michigan Dune", 100, 0.33, 1.5, "Michigan"),
    ("US Silica #1 Dry", 150, 0.27, 2.46, "New Jersey"), ("Kahala Beach", 170, 0.70, 1.52, "Hawaii"),
)

# Table 5.4 "Average Values of Fourier Descriptors for Different Sand Samples": harmonics 1-4.
_TABLE_5_4 = (
    ("Daytona Beach", 0.016378, 0.168487, 0.078809, 0.052109),
    ("Toyoura Beach", 0.016165, 0.139724, 0.100307, 0.0518),
    ("Tecate River", 0.017707, 0.168221, 0.082782, 0.057527),
    ("Michigan Dune", 0.010951, 0.140109, 0.063223, 0.04587),
    ("US-Silica #1 Dry", 0.017826, 0.167989, 0.088005, 0.054268),
    ("Kahala Beach", 0.015493, 0.167344, 0.080716, 0.048941),
)

# Table 7.4 "Geomaterial Database": D50, D10, Cu, location, aspect ratio, elongation, triangularity, squareness,
# size (sample size). None where the table prints "-".
_TABLE_7_4 = (
    ("Daytona", 0.13, 0.08, 1.87, "Florida", 1.423, 0.168487, 0.078809, 0.052109, 130),
    ("Toyoura", 0.20, 0.17, 1.24, "Japan", 1.333, 0.139724, 0.100307, 0.0518, 90),
    ("Michigan", 0.34, 0.26, 1.39, "Michigan", 1.341, 0.140109, 0.063223, 0.04587, 100),
    ("Tecate", 0.95, 0.76, 1.32, "Mexico", 1.421, 0.168221, 0.082782, 0.057527, 150),
    ("#1 Dry", 0.27, 0.13, 2.46, "New Jersey", 1.420, 0.167989, 0.088005, 0.054268, 150),
    ("Kahala", 0.70, 0.50, 1.52, "Hawaii", 1.426, 0.167344, 0.080716, 0.048941, 170),
    ("Hostun", 0.58, 0.41, 1.66, "France", 1.377, None, None, None, 110),
    ("Oxnard", 0.8, 0.53, 1.60, "California", 1.401, None, None, None, 120),
    ("Ala Wai", 1.05, 1.01, 1.05, "Hawaii", 1.500, None, None, None, 200),
    ("Std. Melt", 0.28, 0.14, 2.29, "New Jersey", 1.501, None, None, None, 200),
    ("Loire", 0.73, 0.52, 1.5, "France", 1.403, None, None, None, 130),
    ("Rincon", 0.68, 0.46, 1.61, "Puerto Rico", 1.369, None, None, None, 110),
    ("Long Beach", 0.25, 0.17, 1.56, "California", 1.444, None, None, None, 130),
    ("Fontainebleau", 0.20, 0.11, 1.91, "France", 1.386, None, None, None, 110),
    ("Arroyo Alamar", 0.90, 0.60, 1.55, "Tijuana", 1.438, None, None, None, 140),
    ("Clearwater", 0.18, 0.10, 1.95, "Florida", 1.460, None, None, None, 150),
    ("Rhode Island", 0.25, 0.19, 1.42, "Rhode Island", 1.474, None, None, None, 150),
    ("Boca Grande", 0.20, 0.16, 1.31, "Columbia", 1.425, None, None, None, 230),
    ("Red Sea", 0.44, 0.28, 1.79, "Egypt", 1.369, None, None, None, 90),
    ("Panama Malibu", 0.25, 0.18, 1.47, "Panama", 1.289, None, None, None, 70),
)

HARMONIC_NAMES = ("circularity_h1", "elongation_h2", "triangularity_h3", "squareness_h4")

def canonical_name(name):
    """The table 3.1 name for any name the tables use; other names are returned unchanged.

    Parameters
    ----------
    name : str

    Returns
    -------
    str

    Examples
    --------
    >>> canonical_name("Daytona"), canonical_name("my sand")
    ('Daytona Beach', 'my sand')
    """
    return ALIASES.get(name, name)


def builtin_samples():
    """Every sand of table 3.1 as a `BuiltinSample`.

    Returns
    -------
    list of BuiltinSample

    Examples
    --------
    >>> samples = builtin_samples()
    >>> len(samples), samples[0].name, samples[0].d50_mm, samples[0].source
    (26, 'US-Silica, #1 Dry', 0.27, 'table 3.1')
    """
    return [BuiltinSample(name, location, _ORIGIN.get(name, "beach" if "Beach" in name else "not stated"),
                          d50, d10, cu, "table 3.1")
            for name, d50, d10, cu, location in _TABLE_3_1]


def builtin_facts():
    """Every other number tables 5.2, 5.3, 5.4 and 7.4 print about a sample, as `SampleFact` rows.

    Returns
    -------
    list of SampleFact

    Examples
    --------
    >>> facts = builtin_facts()
    >>> len(facts), facts[0]
    (180, SampleFact(sample='Hostun', quantity='sample_size', value=110.0, source='table 5.2'))
    """
    facts = []
    for name, size in _TABLE_5_2:
        facts.append(SampleFact(canonical_name(name), "sample_size", float(size), "table 5.2"))
    for name, count, d50, cu, location in _TABLE_5_3:
        sample = canonical_name(name.replace("US Silica", "US-Silica"))
        facts += [SampleFact(sample, "particles_analysed", float(count), "table 5.3"),
                  SampleFact(sample, "d50_mm", d50, "table 5.3"), SampleFact(sample, "cu", cu, "table 5.3")]
    for name, *harmonics in _TABLE_5_4:
        for quantity, value in zip(HARMONIC_NAMES, harmonics):
            facts.append(SampleFact(canonical_name(name), f"mean_{quantity}", value, "table 5.4"))
    for name, d50, d10, cu, _location, aspect, *rest in _TABLE_7_4:
        sample = canonical_name(name)
        *harmonics, size = rest
        facts += [SampleFact(sample, "d50_mm", d50, "table 7.4"), SampleFact(sample, "d10_mm", d10, "table 7.4"),
                  SampleFact(sample, "cu", cu, "table 7.4"), SampleFact(sample, "mean_aspect_ratio", aspect, "table 7.4"),
                  SampleFact(sample, "sample_size", float(size), "table 7.4")]
        for quantity, value in zip(HARMONIC_NAMES[1:], harmonics):
            if value is not None:
                facts.append(SampleFact(sample, f"mean_{quantity}", value, "table 7.4"))
    return facts
