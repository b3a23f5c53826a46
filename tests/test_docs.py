"""The manual builds: `mkdocs build --strict` (mkdocs.yml) turns docs/ into a site and fails on any broken link
between its pages."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_the_manual_builds_with_every_link_resolved(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (tmp_path / "site" / "protocols.html").exists()
    assert (tmp_path / "site" / "validation" / "table7_1" / "index.html").exists()
