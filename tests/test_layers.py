"""The package's layers (pyproject.toml, [tool.importlinter]): no module imports from a layer above its own."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_imports_follow_the_declared_layers():
    proc = subprocess.run([sys.executable, "-c", "import sys; from importlinter.cli import lint_imports_command; "
                           "sys.argv = ['lint-imports', '--no-cache']; lint_imports_command()"],
                          cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert "odec layers KEPT" in proc.stdout
    assert "campaign runner without slurm KEPT" in proc.stdout and "run folder below the shear glue KEPT" in proc.stdout
