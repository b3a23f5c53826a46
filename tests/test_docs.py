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


# The pure modules whose every public function has a numpydoc docstring (Parameters, Returns, Examples) with an
# example that runs: the API reference (docs/reference/) renders them, and their examples run here as doctests.
NUMPYDOC_MODULES = ("odec.descriptors.fourier", "odec.descriptors.shape2d", "odec.descriptors.shape3d", "odec.stats",
                    "odec.clumps.mass", "odec.clumps.coverage", "odec.clumps.dem", "odec.clumps.io",
                    "odec.clumps.skeleton", "odec.clumps.builtin", "odec.geometry.outline",
                    "odec.geometry.distance",
                    "odec.geometry.harmonics", "odec.geometry.spherical",
                    "odec.descriptors.describe", "odec.descriptors.describe3d", "odec.shear.analysis",
                    "odec.shear.settings")


def _public_functions(module):
    import inspect

    return [f for name, f in inspect.getmembers(module, inspect.isfunction)
            if not name.startswith("_") and f.__module__ == module.__name__]


@pytest.mark.parametrize("name", NUMPYDOC_MODULES)
def test_pure_modules_have_numpydoc_docstrings_whose_examples_run(name):
    import doctest
    import importlib

    module = importlib.import_module(name)
    functions = _public_functions(module)
    assert functions
    for function in functions:
        doc = function.__doc__ or ""
        for section in ("Parameters\n    ----------", "Returns\n    -------", "Examples\n    --------"):
            assert section in doc, f"{name}.{function.__name__}: no {section.split()[0]} section"
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tested = set()
    for test in finder.find(module):
        if test.examples:
            tested.add(test.name.rsplit(".", 1)[-1])
            runner.run(test)
    assert runner.failures == 0, f"{name}: {runner.failures} doctest example(s) failed"
    assert {f.__name__ for f in functions} <= tested
