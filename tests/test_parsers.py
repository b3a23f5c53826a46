"""Parsers on small real outputs of a LIGGGHTS 3.8 shear run (20 Daytona Beach clumps), committed gzipped."""

import gzip

import pytest

from odec.errors import ParseError
from odec.liggghts.parsers import parse_dump_custom, parse_dump_local, parse_fix_print, parse_log_thermo


def test_log_thermo_blocks(data_dir):
    blocks = parse_log_thermo(data_dir / "clump_run" / "log.liggghts.gz")
    assert len(blocks) > 3
    assert all(b.attrs["complete"] for b in blocks)
    assert list(blocks[0].columns[:2]) == ["Step", "Atoms"]
    assert blocks[-1]["Step"].is_monotonic_increasing


def test_log_cut_mid_run_is_flagged_incomplete(data_dir):
    text = gzip.decompress((data_dir / "clump_run" / "log.liggghts.gz").read_bytes()).decode()
    cut = text[: text.rindex("Loop time")]
    blocks = parse_log_thermo(cut)
    assert blocks[-1].attrs["complete"] is False


def test_fix_print_history(data_dir):
    h = parse_fix_print(data_dir / "clump_run" / "shear.txt.gz")
    assert list(h.columns)[:3] == ["step", "disp_m", "zplaten_m"]
    assert len(h) > 10 and h["step"].is_monotonic_increasing


def test_fix_print_missing_column_raises(data_dir):
    text = gzip.decompress((data_dir / "clump_run" / "shear.txt.gz").read_bytes()).decode()
    lines = text.splitlines()
    lines[5] = " ".join(lines[5].split()[:-1])
    with pytest.raises(ParseError, match="line 6"):
        parse_fix_print("\n".join(lines) + "\n")


def test_dump_custom_with_multisphere_mol(data_dir):
    frames = parse_dump_custom(data_dir / "clump_run" / "final.dump.gz")
    atoms = frames[-1].data
    assert list(atoms.columns) == ["id", "mol", "type", "x", "y", "z", "radius"]
    assert atoms["mol"].nunique() == 20
    assert (atoms.groupby("mol").size() == 39).all()  # the Daytona Beach clump of table 7.8 has 39 spheres
    assert frames[-1].box.shape == (3, 2)


def test_dump_frame_cut_mid_row_raises(data_dir):
    text = gzip.decompress((data_dir / "clump_run" / "final.dump.gz").read_bytes()).decode()
    with pytest.raises(ParseError, match="announces|values for|middle of a line"):
        parse_dump_custom(text[: len(text) // 2])


def test_dump_local_pairs(data_dir):
    frames = parse_dump_local(data_dir / "clump_run" / "final_pairs.dump.gz")
    pairs = frames[-1].data
    assert pairs.shape[1] == 2 and len(pairs) > 0


@pytest.mark.parametrize("parser", [parse_dump_custom, parse_dump_local, parse_fix_print])
def test_binary_garbage_raises(tmp_path, parser):
    path = tmp_path / "garbage.dump"
    path.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ParseError):
        parser(path)


def test_stage_costs_sum_loops_per_odec_stage():
    from odec.liggghts.parsers import parse_stage_costs

    log = "\n".join([
        "Loop time of 0.5 on 1 procs for 1 steps with 10 atoms, finish time x",
        "ODEC_STAGE settle",
        "Loop time of 2.0 on 1 procs for 100 steps with 10 atoms",
        "ODEC_STAGE consolidate",
        "Loop time of 1.0 on 1 procs for 200 steps with 10 atoms",
        "ODEC_CONSOLIDATING ferr=0.1",
        "Loop time of 3.0 on 1 procs for 200 steps with 9 atoms",
        "ODEC_STAGE shear steps=400 from=501",
        "Loop time of 4.0 on 1 procs for 400 steps with 9 atoms", ""])
    costs = parse_stage_costs(log)
    assert list(costs["stage"]) == ["start", "settle", "consolidate", "shear"]
    assert list(costs["steps"]) == [1, 100, 400, 400]
    assert list(costs["seconds"]) == [0.5, 2.0, 4.0, 4.0]
    assert list(costs["atom_steps"]) == [10, 1000, 200 * 10 + 200 * 9, 3600]


def test_screen_record_keeps_the_steps_of_a_preparation_to_a_target_void_ratio():
    from odec.liggghts.markers import parse_screen

    record = parse_screen("ODEC_CONSOLIDATED stage=preparation steady=1 zplaten=0.002\n"
                          "ODEC_STAGE densify\n"
                          "ODEC_DENSITY mu=0.25 e=0.71 target=0.65 steady=1\n"
                          "ODEC_DENSITY mu=0.225 e=0.69 target=0.65 steady=1\n"
                          "ODEC_DENSIFIED mu=0.225 e=0.69 target=0.65\n")
    assert [step["mu"] for step in record.densification] == ["0.25", "0.225", "0.225"]
    assert record.stages == (("densify", {}),) and record.consolidations[0]["stage"] == "preparation"
    assert parse_screen("ODEC_STAGE shear steps=10\n").densification == ()


def test_screen_record_says_where_a_shear_that_stops_after_its_peak_stopped():
    from odec.liggghts.markers import parse_screen

    record = parse_screen("ODEC_STAGE shear steps=4000 from=100\n"
                          "ODEC_SHEAR_STOPPED early=1 travelled=0.0004 tau_max=51000.0 at=0.0002\n")
    assert record.shear_stop == {"early": "1", "travelled": "0.0004", "tau_max": "51000.0", "at": "0.0002"}
    assert parse_screen("ODEC_STAGE shear steps=4000\n").shear_stop is None


def test_screen_record_keeps_each_step_of_a_shape_conversion_by_its_marker():
    from odec.liggghts.markers import parse_screen

    record = parse_screen("ODEC_CONVERTED atoms=31200\n"
                          "ODEC_CONVERSION_RELAXED flid=0 zlid=0.0031\n"
                          "ODEC_CONVERSION_UNLOADED unloaded=1 flid=3.2 ftarget=3.2 zlid=0.0029 ke=1e-12\n")
    assert record.conversion == {"converted": {"atoms": "31200"}, "relaxed": {"flid": "0", "zlid": "0.0031"},
                                 "unloaded": {"unloaded": "1", "flid": "3.2", "ftarget": "3.2", "zlid": "0.0029",
                                              "ke": "1e-12"}}
    assert parse_screen("ODEC_CONVERSIONS atoms=1\nODEC_STAGE shear steps=10\n").conversion == {}
