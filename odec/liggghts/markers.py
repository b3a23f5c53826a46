"""The lines odec's LIGGGHTS scripts print to say where they are and what they did, parsed in one place.

The scripts in ``liggghts_templates/`` print, besides LIGGGHTS' own output:

- ``ODEC_STAGE name k=v ...``: a stage begins (insert, settle, approach, consolidate, shear);
- ``ODEC_CONSOLIDATING ferr=.. force_tol=.. ke_ratio=.. ke_tol=..``: the consolidation criteria, as it goes;
- ``ODEC_CONSOLIDATED stage=preparation|test steady=0|1 ...``: a consolidation ended, steadily or not;
- ``ODEC_DENSITY mu=.. e=.. target=.. steady=..``: a step of the preparation to a target void ratio (the friction
  it consolidated at and the void ratio it reached), and ``ODEC_DENSIFIED`` when that preparation ended;
- ``ODEC_GROWN e=.. target=.. zlid=.. flid=.. scale=..``: the generation by growth ended (the void ratio under the
  lid with the grains at their final size, the lid's height and force, the growth factor reached);
- ``ODEC_CONVERTED atoms=..``, ``ODEC_CONVERSION_RELAXED ...`` and ``ODEC_CONVERSION_UNLOADED unloaded=0|1 flid=..
  ftarget=.. zlid=.. ke=..``: the shape conversion of grown spheres into clumps (the sub-spheres inserted; the
  overlaps relaxed under the lid; the lid's unloading to the test's normal force ended, at it or not);
- ``ODEC_SETTLED at_rest=0|1 step=.. ke_ratio=..``: a settle that ends once the grains are at rest ended, at
  rest or after the fixed settle's steps;
- ``ODEC_SHEAR_STOPPED early=0|1 travelled=..``: a shear that stops after its peak ended, early or at its full
  displacement;
- ``ODEC_RUN_COMPLETE inserted=.. atoms=.. lost=.. ...``: the sentinel, the script's last line.

LIGGGHTS itself prints ``inserted N particle templates`` when grains are inserted, and ``ERROR...`` lines.
:func:`parse_screen` reads a finished run's screen output; `STAGE`, `CONSOLIDATING` and `THERMO_ROW` match one
line at a time, for progress while a run goes.
"""

import re
from dataclasses import dataclass, field

SENTINEL = "ODEC_RUN_COMPLETE"
THERMO_ROW = re.compile(r"^\s*(\d+)\s+\d+\s")  # thermo rows start with step, atoms
STAGE = re.compile(r"^ODEC_STAGE (\w+)(.*)$")
CONSOLIDATING = re.compile(r"^ODEC_CONSOLIDATING ferr=(\S+) force_tol=(\S+) ke_ratio=(\S+) ke_tol=(\S+)")
CONSOLIDATED = re.compile(r"^ODEC_CONSOLIDATED (.*)$")
DENSITY = re.compile(r"^ODEC_DENSI(?:TY|FIED) (.*)$")
SHEAR_STOPPED = re.compile(r"^ODEC_SHEAR_STOPPED (.*)$")
SETTLED = re.compile(r"^ODEC_SETTLED (.*)$")
GROWN = re.compile(r"^ODEC_GROWN (.*)$")
# the shape conversion's markers and the step each names
CONVERSION_STEPS = {"ODEC_CONVERTED": "converted", "ODEC_CONVERSION_RELAXED": "relaxed",
                    "ODEC_CONVERSION_UNLOADED": "unloaded"}
CONVERSION = re.compile(r"^(ODEC_CONVERTED|ODEC_CONVERSION_RELAXED|ODEC_CONVERSION_UNLOADED) (.*)$")
INSERTED = re.compile(r"inserted (\d+) particle templates")
FIELD = re.compile(r"(\w+)=(\S+)")


def fields_of(text):
    """The ``key=value`` fields of a marker line's tail, as strings.

    Parameters
    ----------
    text : str
        What follows the marker word.

    Returns
    -------
    dict of str to str

    Examples
    --------
    >>> fields_of(" inserted=800 atoms=800 lost=0")
    {'inserted': '800', 'atoms': '800', 'lost': '0'}
    """
    return dict(FIELD.findall(text))


@dataclass(frozen=True)
class ScreenRecord:
    """What one run printed, by marker.

    ``errors``: LIGGGHTS' ``ERROR`` lines; ``stages``: (name, fields) of each ``ODEC_STAGE``; ``consolidations``:
    the fields of each ``ODEC_CONSOLIDATED``; ``inserted``: the counts of each insertion; ``sentinel``: the
    sentinel's fields, or None when it was never printed; ``densification``: the fields of each ``ODEC_DENSITY``
    and ``ODEC_DENSIFIED`` line, in order; ``shear_stop``: the fields of ``ODEC_SHEAR_STOPPED``, or None;
    ``grown``: the fields of ``ODEC_GROWN``, or None; ``settled``: the fields of ``ODEC_SETTLED``, or None (a
    settle of fixed length, or none); ``conversion``: the fields of the shape conversion's lines
    by step (``converted``, ``relaxed``, ``unloaded``), empty for a test without one.
    """

    errors: tuple = ()
    stages: tuple = ()
    consolidations: tuple = ()
    inserted: tuple = ()
    sentinel: dict | None = None
    extra: dict = field(default_factory=dict)
    densification: tuple = ()
    shear_stop: dict | None = None
    grown: dict | None = None
    settled: dict | None = None
    conversion: dict = field(default_factory=dict)

    @property
    def complete(self):
        return self.sentinel is not None

    @property
    def test_consolidation_steady(self):
        """Whether the consolidation at the test's friction (the last one) met its criteria."""
        tests = [c for c in self.consolidations if c.get("stage") == "test"]
        return bool(tests) and tests[-1].get("steady") == "1"


def parse_screen(text):
    r"""A run's screen output (``screen.txt``) as a :class:`ScreenRecord`.

    Parameters
    ----------
    text : str
        Everything LIGGGHTS printed.

    Returns
    -------
    ScreenRecord

    Examples
    --------
    >>> record = parse_screen("inserted 800 particle templates\n"
    ...                       "ODEC_STAGE shear steps=60000\n"
    ...                       "ODEC_CONSOLIDATED stage=test steady=1\n"
    ...                       "ODEC_RUN_COMPLETE inserted=800 atoms=800 lost=0\n")
    >>> record.complete, record.test_consolidation_steady, record.inserted, record.sentinel["lost"]
    (True, True, (800,), '0')
    >>> parse_screen("ERROR: Lost atoms: original 800 current 799\n").errors
    ('ERROR: Lost atoms: original 800 current 799',)
    """
    errors, stages, consolidations, inserted, sentinel, densification, shear_stop = [], [], [], [], None, [], None
    grown, settled, conversion = None, None, {}
    for line in text.splitlines():
        if line.lstrip().startswith("ERROR"):
            errors.append(line.strip())
            continue
        if line.startswith(SENTINEL):
            sentinel = fields_of(line[len(SENTINEL):])
            continue
        match = STAGE.match(line)
        if match:
            stages.append((match.group(1), fields_of(match.group(2))))
            continue
        match = CONSOLIDATED.match(line)
        if match:
            consolidations.append(fields_of(match.group(1)))
            continue
        match = DENSITY.match(line)
        if match:
            densification.append(fields_of(match.group(1)))
            continue
        match = SHEAR_STOPPED.match(line)
        if match:
            shear_stop = fields_of(match.group(1))
            continue
        match = SETTLED.match(line)
        if match:
            settled = fields_of(match.group(1))
            continue
        match = GROWN.match(line)
        if match:
            grown = fields_of(match.group(1))
            continue
        match = CONVERSION.match(line)
        if match:
            conversion[CONVERSION_STEPS[match.group(1)]] = fields_of(match.group(2))
            continue
        match = INSERTED.search(line)
        if match:
            inserted.append(int(match.group(1)))
    return ScreenRecord(tuple(errors), tuple(stages), tuple(consolidations), tuple(inserted), sentinel,
                        densification=tuple(densification), shear_stop=shear_stop, grown=grown,
                        settled=settled, conversion=conversion)
