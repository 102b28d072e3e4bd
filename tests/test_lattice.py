"""The lattice study (bvp_chute.reproduce.lattice): what it solves, what it merges and prunes, and that
a rerun gives the same numbers.

* every combination of the nine switches is in the lattice, the presets among them;
* two combinations are merged only when the generated system's parameter vector is equal for the
  scene (the exact reduction): b_length and g2_prefactor merge where d_hat = 1, wall_friction
  where mu_w = 0, nothing else;
* wherever the energy bound prunes a combination of one parameter set, the census (run anyway)
  finds no flowing state;
* a rerun from the cache gives identical rows without solving anything;
* the ranking counts agreements per lattice point, ambiguity axes per stated number.
"""
from __future__ import annotations

import pytest

from bvp_chute import BUILTIN
from bvp_chute.cli import main
from bvp_chute.model import READINGS
from bvp_chute.reproduce import lattice as L
from bvp_chute.solve.census import CensusOptions, census
from bvp_chute.solve.energy import existence_bound
from bvp_chute.solve.problem import Problem


def test_the_lattice_holds_every_combination_and_every_preset():
    combos = L.combinations()
    assert len(combos) == 3 * 2**8 == len({tuple(c.values()) for c in combos})
    assert combos[0] == L.preset_combo("derived")
    for name in READINGS:
        assert L.preset_combo(name) in combos
    reduced = L.combinations({k: v for k, (v, _) in L.REDUCED.items()})
    assert len(reduced) == 96 and all(c["shear_rate"] == "eq38" for c in reduced)


def _key(name, combo, amb=()):
    return L._key(L.Task(name, tuple(amb), tuple(combo.items())))


def test_combinations_merge_only_where_the_parameter_vector_is_equal():
    d = L.preset_combo("derived")
    # figure 14 (d_hat = 1, mu_w = 0.1): B's length and G2's prefactor coincide, the wall friction does not
    assert _key("fig14_mu0.1", d) == _key("fig14_mu0.1", {**d, "b_length": "sigma"}) == \
        _key("fig14_mu0.1", {**d, "g2_prefactor": "sigma0_over_sigma"})
    assert _key("fig14_mu0.1", d) != _key("fig14_mu0.1", {**d, "wall_friction": "appendix_b"})
    # figure 9 (d_hat = 0.5, mu_w = 0): the other way round
    assert _key("fig9", d) == _key("fig9", {**d, "wall_friction": "appendix_b"})
    assert _key("fig9", d) != _key("fig9", {**d, "b_length": "sigma"})
    for k, vals in L.AXES.items():
        if k in ("b_length", "g2_prefactor", "wall_friction"):
            continue
        assert _key("fig9", d) != _key("fig9", {**d, k: vals[1]}), k
    # the ambiguity axes change the scene
    assert _key("fig4", d, (("fig4_r", 0.9), ("smooth_dhat", "d/sigma"))) != \
        _key("fig4", d, (("fig4_r", 0.91), ("smooth_dhat", "d/sigma")))
    assert L.scene_of("fig7", {"fig7_dhat": 10.0, "smooth_dhat": "sigma/d"}).d_hat == pytest.approx(0.1)
    assert L.scene_of("fig9", {"smooth_dhat": "sigma/d"}).d_hat == BUILTIN["fig9"].d_hat     # not a smooth wall


@pytest.mark.slow
def test_the_census_finds_no_flow_wherever_the_bound_prunes_one_parameter_set():
    """Figure 5 (holdup 3.28): every distinct model of the lattice the energy bound prunes there,
    solved by the census all the same."""
    groups = L.distinct_models(L.combinations(), ["meannu_fig5"])
    by = groups[("fig5", (("smooth_dhat", "d/sigma"),))]
    combos = L.combinations()
    pruned = 0
    for key, idx in by.items():
        sc = L.scene_of("fig5", {}).with_(model=L.model_of(combos[idx[0]]))
        if existence_bound(Problem.from_scene(sc)).case not in L.PRUNING_CASES:
            continue
        pruned += 1
        c = census(sc, holdup=sc.holdup, options=CensusOptions(polish=False))
        assert not [s for s in c.states if s.verdict == "flowing"], (key, combos[idx[0]])
    assert pruned >= 10


def test_a_rerun_from_the_cache_gives_identical_rows_without_solving(tmp_path, monkeypatch):
    fixed = {k: v for k, v in L.preset_combo("derived").items() if k != "wall_energy_sign"}
    first = L.run_lattice(tmp_path, fixed=fixed, numbers=("meannu_fig9",))
    assert first["tasks"] == 2 and len(first["rows"]) == 2

    def boom(*a, **k):
        raise AssertionError("solved again")
    monkeypatch.setattr(L, "find_states", boom)
    counted, stepped = [], []
    again = L.run_lattice(tmp_path, fixed=fixed, numbers=("meannu_fig9",), total=counted.append,
                          progress=stepped.append)
    assert again["rows"] == first["rows"]
    assert counted == [2] and len(stepped) == 2          # the progress knows its total (was "k/0")
    # figure 9 under derived: the stated mean nu row as the report computes it
    row = next(r for r in first["rows"] if r["wall_energy_sign"] == "derived")
    assert row["number"] == "meannu_fig9" and row["verdict"] in ("agrees", "disagrees", "not testable")


def test_the_ranking_counts_each_number_under_its_own_ambiguity_axes():
    combos = L.combinations({k: v for k, v in L.preset_combo("derived").items() if k != "f0_collision"})
    rows = []
    for i, c in enumerate(combos):
        for r_ in (0.9, 0.91):
            for dh in ("d/sigma", "sigma/d"):
                ok = (c["f0_collision"] == "mu" and r_ == 0.91)
                rows.append({"combo": i, **c, "fig4_r": r_, "fig7_dhat": "", "smooth_dhat": dh,
                             "number": "meannu_fig4", "verdict": "agrees" if ok else "disagrees"})
        rows.append({"combo": i, **c, "fig4_r": "", "fig7_dhat": "", "smooth_dhat": "", "number": "meannu_fig9",
                     "verdict": "agrees"})
    best = L.best_per_combo(rows, combos)
    assert best[0][0] == 2 and combos[best[0][1]]["f0_collision"] == "mu" and best[0][2]["fig4_r"] == 0.91
    assert best[1][0] == 1
    fl = L.flips(rows, combos, combos[0])
    assert fl[0][:2] == ("(none)", "") and fl[0][2] == 1
    assert ("f0_collision", "mu") in [(k, v) for k, v, _, _ in fl]


def test_lattice_options_are_checked(capsys):
    assert main(["reproduce", "lattice", "--numbers", "meannu_fig99", "--out", "nowhere"]) == 2
    assert "meannu_fig99" in capsys.readouterr().err
    assert main(["reproduce", "fig9", "--reduced", "--out", "nowhere"]) == 2


def test_the_minimum_holdup_case_excludes_no_state_the_census_finds():
    """The flaw the lattice's own check found (a strict xfail until it was mended): q_w/w changes sign
    between two nu samples, so the smallest positive sample (m_min 3.713) bounded nothing.  The bound
    now calls that case wall_mixed and excludes no holdup.  The bound's argument holds for every
    steady state, not only for flows: the state found (slip 1.87) is a near-packed column since that
    class exists (100 % of its holdup within 1 % of nu_m), and it is still a state the bound must not
    exclude."""
    combo = {**L.preset_combo("derived"), "b_reading": "linear", "g2_prefactor": "sigma0_over_sigma",
             "f0_collision": "mu", "f3_bracket": "nu_chi"}
    sc = L.scene_of("fig5", {}).with_(model=L.model_of(combo))
    b = existence_bound(Problem.from_scene(sc))
    c = census(sc, holdup=sc.holdup, options=CensusOptions(polish=False))
    found = [s for s in c.states if s.verdict in ("flowing", "near_packed")]
    assert found and found[0].slip_velocity == pytest.approx(1.868, rel=1e-3)   # holdup 3.282
    assert not b.excludes(sc.holdup), f"the bound excludes holdup {sc.holdup} (m_min {b.min_holdup:.4g})"
    assert b.case == "wall_mixed" and b.wall_supply_range[0] < 0 < b.wall_supply_range[1]


def test_switch_effects_count_verdicts_that_differ_between_pairs_differing_in_one_switch():
    """A synthetic lattice of two switches: verdicts depend on the first only; the second is reported
    as changing nothing, the first with every pair counted."""
    from bvp_chute.reproduce import lattice as L
    a, b = list(L.AXES)[:2]
    va, vb = L.AXES[a][:2], L.AXES[b][:2]
    base = L.combinations()[0]
    combos = [dict(base, **{a: x, b: y}) for x in va for y in vb]
    amb = {k: L.AMBIGUITIES[k][0][0] for k in L.AMBIGUITIES}
    rows = [{"combo": i, **c, **amb, "number": n, "verdict": "agrees" if c[a] == va[1] else "disagrees"}
            for i, c in enumerate(combos) for n in ("meannu_fig9", "meannu_fig10")]
    eff = {k: (d, n, g) for k, d, n, g in L.switch_effects(rows, combos)}
    assert eff[a] == (4, 4, 4)          # two pairs (one per value of b) x two numbers, each flips
    assert eff[b] == (0, 4, 0)
    assert set(eff) == {a, b}           # the other switches have no pairs here
