"""One schema for the shear settings: ShearSettings, ``odec shear``'s options and a campaign's tables all take a
setting's range from odec.shear.settings, so a value refused by one is refused by the others."""

import dataclasses

import pytest

from odec.campaigns.plan import plan_campaign
from odec.campaigns.spec import load_campaign
from odec.cli import build_parser, main
from odec.errors import InputError
from odec.shear.settings import SETTINGS, ShearSettings, check_setting, settings_in_table

BASE = """[campaign]
name = "schema"
[[material]]
name = "spheres"
particles = "spheres"
[grid]
normal_stress_kpa = [100]
[box]
grains = 100
length_mm = 1.9
width_mm = 1.9
"""


def out_of_range(setting):
    """A value just outside the setting's range (or not among its choices)."""
    if setting.choices:
        return "nope" if setting.kind is str else 7
    if setting.high is not None:
        return setting.kind(setting.high * 2 + 1)
    if setting.above is not None:
        return setting.kind(setting.above)
    return setting.kind(setting.low - 1)


def test_every_setting_field_has_a_schema_with_help():
    names = {f.name for f in dataclasses.fields(ShearSettings)} - {"gradation"}
    assert names == set(SETTINGS)
    for setting in SETTINGS.values():
        assert setting.help and setting.kind in (float, int, str, bool), setting.name
        if setting.optional:
            assert setting.derived, f"{setting.name}: an optional setting says what it is when left out"


def test_command_line_options_are_the_schema_options():
    parser = build_parser()
    shear = parser._subparsers._group_actions[0].choices["shear"]
    options = {o for action in shear._actions for o in action.option_strings}
    for setting in SETTINGS.values():
        if setting.option:
            assert setting.option in options, setting.option


def test_campaign_tables_take_exactly_the_schema_keys(tmp_path):
    for table in ("contact", "numerics", "loading"):
        allowed = settings_in_table(table)
        assert allowed, table
        path = tmp_path / f"{table}.toml"
        path.write_text(BASE + f"[{table}]\nnot_a_setting = 1\n")
        with pytest.raises(InputError) as error:
            load_campaign(path)
        assert f"allowed: {', '.join(sorted(allowed))}" in str(error.value)


@pytest.mark.parametrize("name", [n for n, s in SETTINGS.items() if s.kind in (float, int) or s.choices])
def test_a_value_out_of_range_is_refused_everywhere_by_name(tmp_path, capsys, name):
    setting = SETTINGS[name]
    bad = out_of_range(setting)
    with pytest.raises(InputError, match=name):
        check_setting(setting, bad)
    if name not in ("dimension", "protocol"):
        with pytest.raises(InputError, match=name):
            ShearSettings(**{name: bad})
    if setting.table:
        path = tmp_path / "bad.toml"
        value = f'"{bad}"' if isinstance(bad, str) else repr(bad)
        path.write_text(BASE + f"[{setting.table}]\n{setting.campaign_key} = {value}\n")
        with pytest.raises(InputError, match=rf"\[{setting.table}\]\.{setting.campaign_key}: must"):
            plan_campaign(load_campaign(path))
    if setting.option:
        out = tmp_path / "out"
        argv = ["shear", "--particles", "spheres", "-o", str(out), setting.option, str(bad)]
        if setting.choices:  # argparse refuses it, naming the option
            with pytest.raises(SystemExit):
                main(argv)
            assert setting.option in capsys.readouterr().err
        else:
            assert main(argv) == 1
            assert name in capsys.readouterr().err
        assert not out.exists()


def test_a_value_in_range_passes_everywhere(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(BASE + "[contact]\nfriction = 0.3\nmodel = 'hooke/stiffness'\nstiffness_n_per_m = 2e3\n"
                           "[numerics]\ninertial_number = 2e-3\n")
    campaign = load_campaign(path)
    assert campaign.contact == {"friction": 0.3, "contact_model": "hooke/stiffness", "stiffness_n_per_m": 2e3}
    run = plan_campaign(campaign)[0]
    assert (run.settings.friction, run.settings.contact_model, run.settings.inertial_number) == (
        0.3, "hooke/stiffness", 2e-3)
