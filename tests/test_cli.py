import subprocess
import sys

import pytest

from odec.cli import main


def test_help_lists_subcommands(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for command in ("shear", "demo", "clumps", "liggghts"):
        assert command in out


@pytest.mark.parametrize("command", ["shear", "demo"])
def test_every_shear_option_has_its_own_help_text(command, capsys):
    # the options are made from the settings schema, whose help texts may hold a percent sign
    with pytest.raises(SystemExit):
        main([command, "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "option_strings" not in out
    assert "has not risen 1 % above its maximum" in out and "95 % interval" in out


def test_clumps_lists_and_exports(tmp_path, capsys):
    assert main(["clumps"]) == 0
    assert "table 7.8" in capsys.readouterr().out
    target = tmp_path / "d.multisphere"
    assert main(["clumps", "--export", "daytona-beach-3d-1", "-o", str(target)]) == 0
    assert len([l for l in target.read_text().splitlines() if not l.startswith("#")]) == 39
    assert target.with_suffix(".png").stat().st_size > 2000  # a clump file comes with its picture


@pytest.mark.parametrize("args, message", [
    (["--sigma-kpa", "0"], "sigma_kpa"),
    (["--sigma-kpa", "-50"], "sigma_kpa"),
    (["--box-mm", "1", "1"], "five median grains"),
    (["--friction", "nan"], "friction"),
    (["--grains", "0"], "grains"),
    (["--grains", "100000"], "taller than the box is wide"),
    (["--ranks", "0"], "ranks (MPI processes per run) must be >= 1"),
    (["--ranks", "4096"], "4096 MPI processes per run, but this machine has"),
])
def test_bad_shear_values_refused_before_liggghts(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    assert main(["shear", "--particles", "spheres", "-o", str(out)] + args) == 1
    assert message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("text, message", [
    ("0 0 0 nan\n", "NaN"), ("0 0 0 -0.5\n", "radius"), ("", "no sphere")])
def test_bad_clump_file_refused(tmp_path, capsys, text, message):
    clump = tmp_path / "bad.multisphere"
    clump.write_text(text)
    out = tmp_path / "out"
    assert main(["shear", "--particles", str(clump), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert message in err and "bad.multisphere" in err
    assert not out.exists()


@pytest.mark.parametrize("value", ["spheres\nrun 1", "x\ty", "a\x1bb"])
def test_control_characters_refused_in_any_argument(tmp_path, capsys, value):
    assert main(["shear", "--particles", value, "-o", str(tmp_path / "o")]) == 1
    assert "control character" in capsys.readouterr().err
    assert main(["shear", "--particles", "spheres", "-o", str(tmp_path / value)]) == 1


def test_console_script_runs():
    proc = subprocess.run([sys.executable, "-m", "odec.cli", "clumps"], capture_output=True, text=True)
    assert proc.returncode == 0 and "daytona-beach-3d-1" in proc.stdout
