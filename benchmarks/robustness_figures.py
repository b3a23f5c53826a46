"""The robustness figures (issue 9): random and corrupted inputs through odec's public functions, counted.

For each property of tests/test_properties.py and each corruption family of tests/test_corruption.py: inputs tried,
results returned (invariants checked), refusals with odec's documented error, crashes (any other exception: must be
0), wrong error types (an odec error other than the documented one: must be 0) and broken invariants (must be 0).

    .venv/bin/python benchmarks/robustness_figures.py [--examples 200]
"""

import argparse
import gzip
import sys
import tempfile
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

import robustness  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402

PROPERTIES = [
    ("2D masks: describe", robustness.masks_2d, robustness.check_2d_mask),
    ("2D masks: ODEC clump", robustness.masks_2d, robustness.check_2d_clump),
    ("3D masks: ODEC clump, mass properties", robustness.masks_3d, robustness.check_3d_mask),
    ("outlines: describe", robustness.outlines, robustness.check_outline),
    ("clump files: parse, normalise", robustness.clump_texts, robustness.check_clump_text),
    ("sphere unions: mass properties", robustness.sphere_sets, robustness.check_spheres),
    ("campaign values: load, plan", robustness.campaign_dicts, robustness.check_campaign),
]


def tally(name, strategy, check, examples):
    counts = {"tried": 0, "returned": 0, "refused": 0, "crashes": 0, "wrong error types": 0, "broken invariants": 0}
    failures = []

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(strategy)
    def run(value):
        counts["tried"] += 1
        try:
            result = check(value)
        except robustness.WrongError as error:
            counts["wrong error types"] += 1
            failures.append(str(error))
        except robustness.Crash as error:
            counts["crashes"] += 1
            failures.append(str(error))
        except AssertionError as error:
            counts["broken invariants"] += 1
            failures.append(str(error))
        else:
            counts["refused" if result is robustness.REFUSED else "returned"] += 1

    run()
    return counts, failures


def corruption_tally(data_dir):
    families = [("shear.txt.gz", robustness.check_history_text), ("final.dump.gz", robustness.check_dump_text),
                ("final_pairs.dump.gz", lambda t: robustness.check_dump_text(t, local=True)),
                ("log.liggghts.gz", robustness.check_log_text)]
    rows = []
    for name, check in families:
        text = gzip.decompress((data_dir / name).read_bytes()).decode()
        counts = {"tried": 0, "returned": 0, "refused": 0, "crashes": 0, "wrong error types": 0,
                  "broken invariants": 0}
        failures = []
        for label, corrupted in robustness.corrupt_cases(text):
            counts["tried"] += 1
            try:
                result = check(corrupted)
            except robustness.WrongError as error:
                counts["wrong error types"] += 1
                failures.append(f"{label}: {error}")
            except robustness.Crash as error:
                counts["crashes"] += 1
                failures.append(f"{label}: {error}")
            except AssertionError as error:
                counts["broken invariants"] += 1
                failures.append(f"{label}: {error}")
            else:
                counts["refused" if result is robustness.REFUSED else "returned"] += 1
        rows.append((f"corrupted {name[:-3]} (every line cut, mid-row, a column lost, garbage)", counts, failures))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=200, help="random inputs per property (default 200)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    rows = []
    for name, strategy, check in PROPERTIES:
        counts, failures = tally(name, strategy(), check, args.examples)
        rows.append((name, counts, failures))
    with tempfile.TemporaryDirectory() as tmp:
        state = {"k": 0}

        def hostile(value):
            state["k"] += 1
            folder = Path(tmp) / f"case{state['k']}"
            folder.mkdir()
            return robustness.check_hostile_name(value, folder)

        counts, failures = tally("hostile names: library, site, campaign, clump file", robustness.hostile_text(),
                                 hostile, max(20, args.examples // 4))
        rows.append(("hostile names: library, site, campaign, clump file", counts, failures))
    rows += corruption_tally(HERE.parent / "tests" / "data" / "clump_run")
    keys = ["tried", "returned", "refused", "crashes", "wrong error types", "broken invariants"]
    print(f"{'inputs':<72}" + "".join(f"{k:>19}" for k in keys))
    total = dict.fromkeys(keys, 0)
    for name, counts, _ in rows:
        print(f"{name:<72}" + "".join(f"{counts[k]:>19}" for k in keys))
        for k in keys:
            total[k] += counts[k]
    print(f"{'all':<72}" + "".join(f"{total[k]:>19}" for k in keys))
    bad = [(name, f) for name, _, failures in rows for f in failures]
    for name, failure in bad[:20]:
        print(f"  {name}: {failure}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
