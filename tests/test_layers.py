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
    for contract in ("campaign runner without slurm", "run folder below the shear glue", "one test below the executor"):
        assert f"{contract} KEPT" in proc.stdout


def test_internal_imports_are_at_module_top_except_in_the_command_line_front_ends():
    # cli.py and the */commands.py front ends import lazily, so `odec --help` starts in well under a second;
    # everywhere else an import of odec's own code is at the top of its module, where the layers can be seen
    import re

    local = re.compile(r"^\s+from \.+[\w.]* import ")
    found = []
    for path in (REPO / "odec").rglob("*.py"):
        if path.name in ("cli.py", "commands.py"):
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if local.match(line):
                found.append(f"{path.relative_to(REPO)}:{number}: {line.strip()}")
    assert not found, found
