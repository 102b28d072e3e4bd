"""Named readings of the printed wall terms: presets, overrides, what every output records."""
from __future__ import annotations

import dataclasses
import json
import pickle

import pytest

from bvp_chute import ModelOptions, wall_constants
from bvp_chute.model import READINGS, SWITCHES, UNREADABLE_MISPRINTS
from bvp_chute.io.scenefile import loads, to_toml
from bvp_chute.model.scenes import BUILTIN
from conftest import readme_scene

#: What each reading must resolve to (issue: derived = inverse B, multiplying d/sigma_0,
#: G2's prefactor sigma_0/d; printed = every term as printed with one solidus rule for (17), so
#: inverse B; printed_wall = the wall terms as printed with (17) read by two rules; paper_fit = the
#: calibration inverse/d/sigma0_over_sigma).
EXPECTED = {
    "derived": dict(b_reading="inverse", b_length="d", g2_prefactor="sigma0_over_d", wall_friction="paper"),
    "printed": dict(b_reading="inverse", b_length="sigma", g2_prefactor="sigma0_over_sigma", wall_friction="paper"),
    "printed_wall": dict(b_reading="linear", b_length="sigma", g2_prefactor="sigma0_over_sigma",
                         wall_friction="paper"),
    "paper_fit": dict(b_reading="inverse", b_length="d", g2_prefactor="sigma0_over_sigma", wall_friction="paper"),
}


def test_the_default_is_derived():
    m = ModelOptions()
    assert m.reading == "derived" and m.overrides == () and m.label == "derived"
    assert m.switches == EXPECTED["derived"]
    assert (m.b_reading, m.b_length, m.g2_prefactor, m.wall_friction) == tuple(EXPECTED["derived"].values())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_each_preset_resolves_as_listed(name):
    m = ModelOptions.preset(name)
    assert m == ModelOptions(reading=name)
    assert m.switches == EXPECTED[name]
    assert set(READINGS) == set(EXPECTED) and list(SWITCHES) == list(EXPECTED[name])


def test_only_the_as_printed_readings_list_the_misprints_they_do_not_use():
    assert READINGS["printed"].exceptions == UNREADABLE_MISPRINTS
    assert READINGS["printed_wall"].exceptions == UNREADABLE_MISPRINTS
    assert READINGS["derived"].exceptions == () and READINGS["paper_fit"].exceptions == ()
    eqs = " ".join(e for e, _ in UNREADABLE_MISPRINTS)
    assert "(17)" in eqs
    # the computable printed forms are switches now (FORM_SWITCHES), no longer misprints left unused
    from bvp_chute.model import MEANINGS
    printed_forms = " ".join(v for k in ("f0_collision", "f3_bracket", "f3_coefficient", "wall_energy_sign",
                                         "shear_rate") for v in MEANINGS[k].values())
    for eq in ("(50)", "(34)", "(37)", "(54)"):
        assert eq not in eqs and eq in printed_forms
    assert READINGS["paper_fit"].kind == "calibration" and "not a derivation" in READINGS["paper_fit"].summary


def test_a_switch_next_to_a_preset_overrides_it_and_is_recorded():
    m = ModelOptions(reading="derived", b_reading="linear")
    assert m.b_reading == "linear" and m.b_length == "d"
    assert m.overrides == (("b_reading", "linear"),) and m.label == "derived+b_reading=linear"
    rec = m.record()
    assert rec["reading"] == "derived" and rec["b_reading"] == "linear" and rec["overrides"] == {"b_reading": "linear"}
    json.dumps(rec)
    # replace(reading=...) keeps the explicit override, changes the rest
    p = dataclasses.replace(m, reading="printed_wall")
    assert p.b_reading == "linear" and p.g2_prefactor == "sigma0_over_sigma" and p.label == "printed_wall+b_reading=linear"
    # and replace() of a switch sets an override
    q = dataclasses.replace(ModelOptions(), g2_prefactor="sigma0_over_sigma")
    assert q.switches == EXPECTED["paper_fit"] and q.reading == "derived"
    assert pickle.loads(pickle.dumps(m)) == m and hash(m) == hash(pickle.loads(pickle.dumps(m)))


@pytest.mark.parametrize("kw,field", [(dict(reading="kinetic"), "reading"), (dict(b_reading="quad"), "b_reading"),
                                      (dict(overrides=(("colour", "red"),)), "colour")])
def test_bad_readings_name_the_field_and_the_choices(kw, field):
    with pytest.raises(ValueError) as e:
        ModelOptions(**kw)
    assert field in str(e.value)
    if "reading" in kw:
        assert "'derived', 'printed', 'printed_wall', 'paper_fit'" in str(e.value)


def test_readings_change_the_wall_constants_they_should():
    d = wall_constants(0.414, 0.5, 0.95, 0.0, ModelOptions.preset("derived"))
    p = wall_constants(0.414, 0.5, 0.95, 0.0, ModelOptions.preset("printed_wall"))
    f = wall_constants(0.414, 0.5, 0.95, 0.0, ModelOptions.preset("paper_fit"))
    assert (d.b1, d.b2) == (0.0, 0.625) and (p.b1, p.b2) == (0.625, 0.0)
    # paper_fit differs from derived only by G2's prefactor: sigma_0/sigma = d_hat x sigma_0/d
    assert f.g2a == pytest.approx(0.5 * d.g2a, rel=1e-14) and f.g2b == pytest.approx(0.5 * d.g2b, rel=1e-14)
    assert d.G1 == p.G1 == f.G1 and d.C_w == p.C_w


def test_printed_reads_every_inline_fraction_by_one_rule_and_takes_every_printed_form():
    """``printed`` reads both solidi of (17) as a/bc = a/(bc): B = pi(1 + 5/(8 nu chi))/(12 sqrt 2),
    the derived grouping, so wherever d_hat = 1 (sigma = d: B's length and G2's prefactor coincide)
    its wall is derived's, to the last bit; its bulk and the sign of (50) are the printed forms."""
    from bvp_chute.model import FORM_SWITCHES, SOLIDUS_RULE
    m = ModelOptions.preset("printed")
    assert m.b_reading == ModelOptions.preset("derived").b_reading == "inverse"
    assert "a/bc = a/(bc)" in SOLIDUS_RULE and "inverse" in SOLIDUS_RULE
    assert m.forms == {"f0_collision": "mu", "f3_bracket": "nu_chi", "f3_coefficient": "printed",
                       "wall_energy_sign": "printed", "shear_rate": "eq54"}
    assert all(m.forms[k] != v.values[0] for k, v in FORM_SWITCHES.items())
    for s_hat in (0.0, 0.2, 0.4):
        a = wall_constants(s_hat, 1.0, 0.84, 0.41, m)
        b = wall_constants(s_hat, 1.0, 0.84, 0.41, ModelOptions.preset("derived"))
        assert a == b
    # and not where d_hat != 1 (figure 9's wall: the length and the prefactor differ)
    assert wall_constants(0.414, 0.5, 0.95, 0.0, m) != wall_constants(0.414, 0.5, 0.95, 0.0, ModelOptions())


def test_builtin_scenes_use_the_default():
    assert all(sc.model == ModelOptions() for sc in BUILTIN.values())


def test_scene_file_reading_key_and_round_trip():
    text = readme_scene()
    assert 'reading = "derived"' in text
    sf = loads(text.replace('reading = "derived"', 'reading = "printed"\nb_length = "d"'))
    m = sf.scene.model
    assert m.reading == "printed" and m.b_length == "d" and m.overrides == (("b_length", "d"),)
    back = loads(to_toml(sf.scene))
    assert back.scene.model == m
    with pytest.raises(ValueError) as e:
        loads(text.replace('reading = "derived"', 'reading = "kinetic"'))
    assert "model.reading" in str(e.value) and "'derived', 'printed', 'printed_wall', 'paper_fit'" in str(e.value)


def test_reading_flag_on_check_and_scenes(capsys):
    from bvp_chute.cli import main
    assert main(["check", "fig9", "--reading", "printed_wall"]) == 0
    out = capsys.readouterr().out
    assert "reading printed_wall (b_reading=linear, b_length=sigma, g2_prefactor=sigma0_over_sigma" in out
    assert main(["scenes", "fig9", "--reading", "paper_fit"]) == 0
    out = capsys.readouterr().out
    assert loads(out).scene.model.reading == "paper_fit"
    assert main(["check", "fig9", "--reading", "nonsense"]) == 2
    assert "--reading" in capsys.readouterr().err
