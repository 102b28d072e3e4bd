"""Scene files and built-in scenes: the strict schema, and the captions of figures 3-19.

Every error must name the key with its table, the value given and what is allowed.
The built-in scenes are checked against the parameters printed in the paper's captions
(§6), transcribed here once by hand from the paper's text.
"""
from __future__ import annotations

import math
import re
import warnings

import pytest

from bvp_chute import ModelOptions, Scene, SolverOptions
from bvp_chute.io.scenefile import SceneFile, load, load_scene, loads, to_toml
from bvp_chute.model.scenes import BUILTIN, FIGURES, NOTES, builtin
from conftest import readme_scene

#: The README's scene (figure 9).
README_SCENE = readme_scene()


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def test_readme_scene_is_figure_9():
    sf = loads(README_SCENE)
    assert isinstance(sf, SceneFile) and sf.method == "collocation"
    ref = BUILTIN["fig9"]
    for f in ("alpha_deg", "r", "r_w", "mu", "mu_w", "s_hat", "d_hat", "surface_nu"):
        assert getattr(sf.scene, f) == getattr(ref, f), f
    assert math.isclose(sf.scene.holdup, ref.holdup, rel_tol=1e-12)
    assert sf.scene.model == ModelOptions() and sf.solver == SolverOptions(tol=1e-8)


def test_load_scene_from_file_and_name(tmp_path):
    p = tmp_path / "steeper.toml"
    p.write_text(_edit(README_SCENE, 'name = "fig9"\n', ""))
    sc = load_scene(p)
    assert sc.name == "steeper"          # default name: the file's stem
    assert load_scene(str(p)) == sc
    assert load_scene("fig9") is BUILTIN["fig9"]


def test_integers_are_numbers_and_solver_table_maps():
    text = _edit(README_SCENE, "alpha_deg = 20.7", "alpha_deg = 21")
    text = _edit(text, 'tol = 1e-8\n',
                 'tol = 1e-8\nformulation = "height"\nguesses = ["dilute", "dense"]\n'
                 "continuation = false\nmax_nodes = 5000\n")
    sf = loads(text)
    assert sf.scene.alpha_deg == 21
    assert sf.solver == SolverOptions(tol=1e-8, formulation="height", guesses=("dilute", "dense"),
                                      continuation=False, max_nodes=5000)


def test_height_scene():
    text = _edit(README_SCENE, "holdup = 2.461 ", "height = 23.0\nsurface_nu = 1e-2 ")
    sc = loads(text).scene
    assert sc.holdup is None and sc.height == 23.0 and sc.surface_nu == 1e-2


def test_model_table_selects_the_variant():
    text = _edit(README_SCENE, "concentration_gradient_flux = false", "concentration_gradient_flux = true")
    text = _edit(text, '"ma_ahmadi"', '"carnahan_starling"')
    assert loads(text).scene.model.variant == "carnahan_starling_cgflux"


REQUIRED = ["flow.alpha_deg", "particles.r", "particles.mu", "wall.r_w", "wall.mu_w", "wall.s_hat",
            "wall.d_hat"]

#: (edit of the README scene, substrings the message must contain)
BAD = {
    "unknown top-level key": (("name = \"fig9\"\n", 'name = "fig9"\ncolour = "red"\n'),
                              ["colour", '"red"', "not a known key", "allowed", "flow"]),
    "unknown key in a table": (("alpha_deg = 20.7", "alpha_dge = 20.7"),
                               ["flow.alpha_dge", "20.7", "allowed", "did you mean flow.alpha_deg"]),
    "unknown key in [model]": (("concentration_gradient_flux = false", "cg_flux = false"),
                               ["model.cg_flux", "false", "allowed", "concentration_gradient_flux"]),
    "unknown key in [solver]": (("tol = 1e-8", "tolerance = 1e-8"),
                                ["solver.tolerance", "1e-08", "did you mean solver.tol"]),
    "string for a number": (("alpha_deg = 20.7", 'alpha_deg = "20.7"'),
                            ["flow.alpha_deg", '"20.7"', "a string", "allowed: a number"]),
    "boolean for a number": (("r = 0.8", "r = true"), ["particles.r", "true", "a boolean", "a number"]),
    "number for a boolean": (("concentration_gradient_flux = false", "concentration_gradient_flux = 0"),
                             ["model.concentration_gradient_flux", "= 0", "true or false"]),
    "number for a string": (('radial_distribution = "ma_ahmadi"', "radial_distribution = 1"),
                            ["model.radial_distribution", "= 1", "a string", "ma_ahmadi"]),
    "float for an integer": (("tol = 1e-8", "tol = 1e-8\nmax_nodes = 5000.5"),
                             ["solver.max_nodes", "5000.5", "an integer"]),
    "table given as a value": (("name = \"fig9\"\n", 'name = "fig9"\nparticles = 3\n'),
                               ["particles", "= 3", "a table [particles]"]),
    "missing table": (("[particles]\nr = 0.8\nmu = 0.0\n", ""), ["[particles] is missing", "r, mu"]),
    "alpha out of range": (("alpha_deg = 20.7", "alpha_deg = 95.0"),
                           ["flow.alpha_deg", "95", "0 < alpha_deg < 90"]),
    "alpha not finite": (("alpha_deg = 20.7", "alpha_deg = nan"), ["flow.alpha_deg", "nan", "finite"]),
    "r out of range": (("r = 0.8", "r = 1.2"), ["particles.r", "1.2", "0 < r <= 1"]),
    "mu negative": (("mu = 0.0", "mu = -0.1"), ["particles.mu", "-0.1", "mu >= 0"]),
    "wall geometry": (("s_hat = 0.414", "s_hat = 0.9"), ["wall.s_hat", "0.9", "wall.d_hat", "s_hat <= d_hat"]),
    "holdup out of range": (("holdup = 2.461", "holdup = 0.0"), ["flow.holdup", "0.0", "holdup > 0"]),
    "surface_nu out of range": (("holdup = 2.461", "height = 23.0\nsurface_nu = 0.7"),
                                ["flow.surface_nu", "0.7", "0 < surface_nu < 0.644"]),
    "tol out of range": (("tol = 1e-8", "tol = 1.0"), ["solver.tol", "1.0", "1e-14 <= tol <= 0.1"]),
    "bad model choice": (('"ma_ahmadi"', '"percus_yevick"'),
                         ["model.radial_distribution", "percus_yevick", "'ma_ahmadi'"]),
    "both holdup and height": (("holdup = 2.461", "holdup = 2.461\nheight = 23.0"),
                               ["flow.holdup", "2.461", "flow.height", "23.0", "exactly one"]),
    "neither holdup nor height": (("holdup = 2.461", ""), ["flow.holdup", "flow.height", "exactly one"]),
    "surface_nu with holdup": (("holdup = 2.461", "holdup = 2.461\nsurface_nu = 1e-3"),
                               ["flow.surface_nu", "0.001", "only with flow.height"]),
    "method unknown": (('method = "collocation"', 'method = "simplex"'),
                       ["solver.method", '"simplex"', "'collocation', 'paper'"]),
    "unknown method": (('method = "collocation"', 'method = "shooting"'),
                       ["solver.method", '"shooting"', "'collocation'"]),
    "bad guess name": (("tol = 1e-8", 'tol = 1e-8\nguesses = ["warm"]'), ["solver.guesses", "warm"]),
    "not TOML": (("alpha_deg = 20.7", "alpha_deg = = 20.7"), ["not valid TOML"]),
}


@pytest.mark.parametrize("kind", list(BAD))
def test_bad_scene_file(kind):
    (old, new), parts = BAD[kind]
    text = _edit(README_SCENE, old, new)
    if kind == "table given as a value":
        text = _edit(text, "[particles]\nr = 0.8\nmu = 0.0\n", "")
    with pytest.raises(ValueError) as e:
        loads(text, source="case.toml")
    msg = str(e.value)
    lines = msg.splitlines()
    assert all(line.startswith("case.toml: ") for line in lines), msg
    assert len(lines) == PROBLEMS.get(kind, 1), msg           # one line a problem, no echo of it
    for p in parts:
        assert p in msg, (kind, p, msg)


#: edits of BAD that make more than one problem (the line count of their message)
PROBLEMS = {"unknown key in a table": 2}         # the misspelt key, and the required one it misses


def test_every_problem_of_a_file_is_listed_one_line_each():
    text = _edit(README_SCENE, "alpha_deg = 20.7", "alpha_deg = 95.0\nalpha_dge = 20.7")
    text = _edit(text, "holdup = 2.461 ", "holdup = 2.461\nheight = 23.0 ")
    text = _edit(text, "r = 0.8", 'r = "x"')
    text = _edit(text, "r_w = 0.95", "r_w = 1.5")
    text = re.sub(r"(?m)^d_hat = .*\n", "", text)
    text = _edit(text, "tol = 1e-8", "tol = 5.0")
    with pytest.raises(ValueError) as e:
        loads(text, source="case.toml")
    lines = str(e.value).splitlines()
    want = ["flow.alpha_dge = 20.7 is not a known key", 'particles.r = "x" (a string) is not valid',
            "wall.d_hat is missing", "flow.holdup = 2.461 and flow.height = 23.0 are both given",
            "flow.alpha_deg = 95.0 is not valid; allowed: 0 < alpha_deg < 90",
            "wall.r_w = 1.5 is not valid; allowed: 0 < r_w <= 1", "solver.tol = 5.0 is not valid"]
    assert len(lines) == len(want), lines
    for w in want:
        assert sum(line.startswith(f"case.toml: {w}") for line in lines) == 1, (w, lines)


def test_a_cross_field_problem_is_listed_beside_the_others():
    text = _edit(README_SCENE, "s_hat = 0.414", "s_hat = 0.9")          # s_hat > d_hat: the wall's check
    text = _edit(text, "tol = 1e-8", "tol = 5.0")
    with pytest.raises(ValueError) as e:
        loads(text, source="case.toml")
    lines = str(e.value).splitlines()
    assert len(lines) == 2, lines
    assert sum("wall.s_hat = 0.9" in x for x in lines) == 1 and sum("solver.tol = 5.0" in x for x in lines) == 1


@pytest.mark.parametrize("key", REQUIRED)
def test_missing_required_key(key):
    table, name = key.split(".")
    text = re.sub(rf"(?m)^{name} = .*\n", "", README_SCENE, count=1)
    assert text != README_SCENE
    with pytest.raises(ValueError) as e:
        loads(text)
    msg = str(e.value)
    assert key in msg and "missing" in msg and "allowed" in msg


def test_friction_warning_names_the_table():
    text = _edit(README_SCENE, "mu = 0.0", "mu = 0.6")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        sc = loads(text).scene
    assert sc.mu == 0.6
    assert any("particles.mu = 0.6" in str(x.message) for x in w)


def test_unknown_name_and_missing_file(tmp_path):
    with pytest.raises(ValueError, match=r"scene = 'fig14_mu0\.25'.*did you mean 'fig14_mu0\.2'"):
        load("fig14_mu0.25")
    with pytest.raises(ValueError, match="no such file"):
        load(str(tmp_path / "absent.toml"))
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(ValueError, match="not UTF-8"):
        load(bad)


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_builtin_round_trips_through_toml(name):
    sc = BUILTIN[name]
    assert loads(to_toml(sc, comment=NOTES[name])).scene == sc


def test_solver_options_round_trip():
    opt = SolverOptions(tol=1e-6, guesses=("dilute",), continuation=False)
    sf = loads(to_toml(BUILTIN["fig10"], opt))
    assert sf.solver == opt and sf.scene == BUILTIN["fig10"]


# ------------------------------------------------------------------ the captions

#: Caption (and, where the caption is silent, text) parameters of figures 3-19.
CAPTIONS = {
    3: dict(alpha_deg=42.75, r=0.84, r_w=0.84, mu=0.41, mu_w=0.41, d_hat=1.0, height=16.0),
    4: dict(alpha_deg=17.0, r=0.9, r_w=0.9, mu=0.45, mu_w=0.45, s_hat=0.0, d_hat=10.0),
    5: dict(alpha_deg=17.0, r=0.9, r_w=0.9, mu=0.45, mu_w=0.45, s_hat=0.0, d_hat=10.0),
    6: dict(alpha_deg=17.0, s_hat=0.0, d_hat=10.0, r=0.85, r_w=0.85, mu=0.4, mu_w=0.4, height=9.0),
    7: dict(alpha_deg=30.0, s_hat=0.0, d_hat=2.0, r_w=0.8, r=0.6, mu=0.0, mu_w=0.0, height=25.0),
    8: dict(alpha_deg=30.0, s_hat=0.0, d_hat=2.0, r_w=0.8, r=0.8, mu=0.0, mu_w=0.0, height=30.0),
    9: dict(alpha_deg=20.7, s_hat=0.414, d_hat=0.5, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0),
    10: dict(alpha_deg=20.7, s_hat=0.414, d_hat=0.5, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0),
    **{f: dict(s_hat=0.0, d_hat=1.0, height=20.0, r=0.9, r_w=0.9, mu=0.0, mu_w=0.0) for f in (11, 12, 13)},
    14: dict(alpha_deg=42.75, r=0.84, r_w=0.84, s_hat=0.0, d_hat=1.0, height=16.0),
    15: dict(alpha_deg=42.75, r=0.84, r_w=0.84, s_hat=0.4, d_hat=1.0, height=16.0),
    16: dict(alpha_deg=42.75, r=0.84, r_w=0.84, s_hat=0.4, d_hat=1.0, height=16.0),
    17: dict(alpha_deg=17.0, s_hat=0.0, d_hat=1.0, r_w=0.9, mu=0.0, mu_w=0.0, height=20.0),
    18: dict(d_hat=1.0, r=0.9, r_w=0.9, mu=0.0, mu_w=0.0, height=20.0, alpha_deg=17.0),
    19: dict(r=0.9, r_w=0.9, mu=0.0, mu_w=0.0, height=20.0, alpha_deg=17.0),
}
#: Stated mean nu and H/d: the holdup is their product.
MEAN_NU = {4: (0.641, 20.0), 5: (0.547, 6.0), 9: (0.107, 23.0), 10: (0.444, 14.0)}


def test_every_figure_has_scenes():
    assert sorted(FIGURES) == list(range(3, 20))
    assert all(name in BUILTIN for names in FIGURES.values() for name in names)
    assert sum(map(len, FIGURES.values())) == len(BUILTIN)


@pytest.mark.parametrize("fig", sorted(CAPTIONS))
def test_scenes_follow_the_caption(fig):
    for name in FIGURES[fig]:
        sc = builtin(name)
        assert sc.name == name
        for k, v in CAPTIONS[fig].items():
            assert getattr(sc, k) == v, (name, k)
        if fig in MEAN_NU:
            assert math.isclose(sc.holdup, MEAN_NU[fig][0] * MEAN_NU[fig][1], rel_tol=1e-12)
        else:
            assert sc.holdup is None and sc.surface_nu == 1e-2      # the headline surface nu
        if fig in (14, 15, 16):
            assert sc.mu == sc.mu_w          # caption: mu_w = mu


def test_several_curves_and_chosen_values_are_documented():
    assert FIGURES[3] == ["fig3_s0", "fig3_s0.2", "fig3_s0.4"]
    assert "fig14_mu0.2" in FIGURES[14] and builtin("fig14_mu0.2").mu == 0.2
    for fig in range(11, 20):
        assert len(FIGURES[fig]) >= 3
        varied = {tuple(getattr(BUILTIN[n], k) for k in ("alpha_deg", "r", "mu", "s_hat", "d_hat"))
                  for n in FIGURES[fig]}
        assert len(varied) == len(FIGURES[fig])          # one scene per curve, all different
        for n in FIGURES[fig]:
            assert "not stated in the paper; chosen" in NOTES[n], n
    for fig in range(3, 11):
        for n in FIGURES[fig]:
            assert "chosen" not in NOTES[n], n
    # figures 12-13 plot figure 11's flows, figure 16 figure 15's
    strip = lambda sc: Scene(**{**sc.__dict__, "name": "x"})      # noqa: E731
    for a, b in ((11, 12), (11, 13), (15, 16)):
        assert [strip(BUILTIN[n]) for n in FIGURES[a]] == [strip(BUILTIN[n]) for n in FIGURES[b]]
