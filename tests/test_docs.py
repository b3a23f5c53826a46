"""The manual builds: `mkdocs build --strict` (mkdocs.yml) turns docs/ into a site, with the API reference made
from the docstrings, and fails on any broken link between its pages or a docstring that disagrees with its
function's signature."""

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_the_manual_builds_with_every_link_resolved(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (tmp_path / "site" / "protocols.html").exists()
    assert (tmp_path / "site" / "validation" / "table7_1" / "index.html").exists()
    reference = (tmp_path / "site" / "reference" / "stats.html").read_text()
    assert "sample_size_study" in reference and "Parameters" in reference


# Every public function and method of the package has a numpydoc docstring (Parameters when it takes any, and
# Returns or Yields); the API reference (docs/reference/) renders them, and every example in them runs here as a
# doctest. In the pure modules, and in a few whose examples are cheap (a temporary file, the built-in library),
# every public function also has an example. The command-line front ends are argparse handlers, documented by
# their --help and docs/.
EXAMPLE_MODULES = ("odec.descriptors.fourier", "odec.descriptors.shape2d", "odec.descriptors.shape3d", "odec.stats",
                   "odec.clumps.mass", "odec.clumps.coverage", "odec.clumps.dem", "odec.clumps.io",
                   "odec.clumps.skeleton", "odec.clumps.builtin", "odec.clumps.shapes", "odec.clumps.report",
                   "odec.geometry.outline", "odec.geometry.distance", "odec.geometry.harmonics",
                   "odec.geometry.spherical", "odec.descriptors.describe", "odec.descriptors.describe3d",
                   "odec.grains.masks", "odec.grains.grain2d", "odec.grains.grain3d", "odec.grains.virtual",
                   "odec.shear.analysis", "odec.shear.settings", "odec.shear.setup", "odec.shear.gradation",
                   "odec.shear.protocols", "odec.liggghts.seeds", "odec.liggghts.markers", "odec.liggghts.stl",
                   "odec.liggghts.parsers", "odec.library.builtin", "odec.library.store", "odec.validation",
                   "odec.atomic", "odec.examples", "odec.figures")
CLI_FRONT_ENDS = ("odec.cli", "odec.campaigns.commands", "odec.library.commands")


def _modules():
    import pkgutil

    import odec

    return sorted(m.name for m in pkgutil.walk_packages(odec.__path__, "odec.") if m.name not in CLI_FRONT_ENDS)


def _public_functions(module):
    """The module's own public functions, and the public methods of its own public classes."""
    import inspect

    found = []
    for name, member in inspect.getmembers(module):
        if name.startswith("_") or getattr(member, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(member):
            found.append((name, member))
        elif inspect.isclass(member):
            for attribute, value in vars(member).items():
                value = value.__func__ if isinstance(value, (classmethod, staticmethod)) else value
                if not attribute.startswith("_") and inspect.isfunction(value):
                    found.append((f"{name}.{attribute}", value))
    return found


def _takes_parameters(function):
    import inspect

    return any(p for p in inspect.signature(function).parameters if p not in ("self", "cls"))


def test_every_module_but_the_command_line_front_ends_is_checked_below():
    assert set(EXAMPLE_MODULES) <= set(_modules())
    assert len(_modules()) > 40


@pytest.mark.parametrize("name", _modules())
def test_public_functions_have_numpydoc_docstrings_whose_examples_run(name):
    import doctest
    import importlib
    import inspect

    module = importlib.import_module(name)
    functions = _public_functions(module)
    for qualified, function in functions:
        doc = inspect.getdoc(function) or ""
        if _takes_parameters(function):
            assert "Parameters\n----------" in doc, f"{name}.{qualified}: no Parameters section"
        assert "Returns\n-------" in doc or "Yields\n------" in doc, f"{name}.{qualified}: no Returns section"
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tested = set()
    for test in finder.find(module):
        if test.examples:
            tested.add(test.name[len(name) + 1:])
            runner.run(test)
    assert runner.failures == 0, f"{name}: {runner.failures} doctest example(s) failed"
    if name in EXAMPLE_MODULES:
        untested = {q for q, _ in functions if "." not in q} - tested
        assert not untested, f"{name}: no example for {sorted(untested)}"
