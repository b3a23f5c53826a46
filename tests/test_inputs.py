"""Inputs refused consistently, example grains by name, coefficient files refit at their own degree (issue 16)."""

import numpy as np
import pandas as pd
import pytest

from odec.cli import main
from odec.examples import example_grain_names, example_grain_path, resolve_input
from odec.errors import InputError

GRAIN = "example:ma106a-00002"


def _inputs(tmp_path):
    mask3 = np.zeros((20, 20, 20), bool)
    mask3[4:16, 5:15, 6:14] = True
    mask2 = np.zeros((40, 40), bool)
    mask2[8:30, 10:32] = True
    np.save(tmp_path / "grain3d.npy", mask3)
    np.save(tmp_path / "grain2d.npy", mask2)
    return [GRAIN, str(tmp_path / "grain3d.npy"), str(tmp_path / "grain2d.npy")]


@pytest.mark.parametrize("size", ["0", "-1", "nan"])
def test_a_bad_voxel_size_is_refused_for_every_input_kind(tmp_path, capsys, size):
    for grain in _inputs(tmp_path):
        for command in (["describe", grain, "--voxel-size", size, "-o", str(tmp_path / "d")],
                        ["clump", grain, "--voxel-size", size, "-o", str(tmp_path / "c")]):
            assert main(command) == 1, command
            err = capsys.readouterr().err
            assert ("voxel size (mm) must be" in err or "pixel size (mm) must be" in err) and ("grain" in err or "MA106A" in err), (command, err)
    assert not (tmp_path / "d").exists() and not list(tmp_path.glob("c*"))


def test_a_folder_without_slices_says_so_first(tmp_path, capsys):
    empty = tmp_path / "scan"
    empty.mkdir()
    (empty / "notes.txt").write_text("no slices here")
    for command in (["describe", str(empty), "-o", str(tmp_path / "d")], ["clump", str(empty), "-o",
                                                                           str(tmp_path / "c")]):
        assert main(command) == 1
        assert "holds no .tif/.tiff/.png slices" in capsys.readouterr().err


def test_example_grains_load_by_name(tmp_path, capsys):
    assert len(example_grain_names()) == 5
    path = example_grain_path("ma106a-00013")
    assert path.is_file() and (path.parent / "LICENSE").read_text().startswith("The five .dat files")
    assert resolve_input("grain.png") == "grain.png"
    with pytest.raises(InputError, match="ma106a-00002"):
        resolve_input("example:nope")
    assert main(["examples"]) == 0
    assert "example:ma106a-00017" in capsys.readouterr().out
    assert main(["clump", "example:ma106a-00013", "--size-mm", "0.4", "--voxels-across", "30", "-o",
                 str(tmp_path / "g13")]) == 0
    assert (tmp_path / "g13.multisphere").exists()


def test_coefficient_files_are_refit_at_their_own_degree_and_the_unit_is_stated(tmp_path, capsys):
    assert main(["describe", GRAIN, "--voxels-across", "40", "-o", str(tmp_path / "own")]) == 0
    out = capsys.readouterr().out
    assert "read as millimetres" in out and "refit at degree 30" in out
    row = pd.read_csv(tmp_path / "own" / "descriptors.csv").iloc[0]
    assert row["sh_degree"] == 30 and row["sh_source_degree"] == 30
    assert main(["describe", GRAIN, "--voxels-across", "40", "--sh-degree", "12", "--size-mm", "0.4", "-o",
                 str(tmp_path / "twelve")]) == 0
    assert "equivalent diameter of 0.4 mm" in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "twelve" / "descriptors.csv").iloc[0]["sh_degree"] == 12


def test_a_degree_zero_file_is_flagged_as_a_sphere(tmp_path, capsys):
    sphere = tmp_path / "ball.dat"
    sphere.write_text(f"{0:4d}{0:4d}{1.5:20.10f}{0.0:20.10f}\n")
    assert main(["describe", str(sphere), "--voxels-across", "40", "-o", str(tmp_path / "d")]) == 0
    assert "ball.dat holds only degree 0: it describes a sphere" in capsys.readouterr().out
    row = pd.read_csv(tmp_path / "d" / "descriptors.csv").iloc[0]
    assert row["sh_source_degree"] == 0
    assert row["wadell_sphericity"] == pytest.approx(1.0, abs=0.03)
