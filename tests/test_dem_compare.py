"""The committed model-against-DEM comparison (validation/dem/data/comparison.csv/.json).

Made by ``python validation/dem/compare.py --out validation/dem`` (see validation/dem/README.md).
The tests read the committed files and check them against the committed DEM data; one
re-solves a single state from its recorded start and checks it against its committed row.
They fail, not skip, when a file is missing.
"""
from __future__ import annotations

import csv
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bvp_chute.solve.census import CLASSES as CENSUS_CLASSES

ROOT = Path(__file__).resolve().parents[1]
DEM = ROOT / "validation" / "dem"
DATA = DEM / "data"
FIGURES = DEM / "figures"
READINGS = ("derived", "printed_wall", "paper_fit")
STATE_CLASSES = CENSUS_CLASSES
#: the re-solved state agrees with its committed row to this (relative)
RESOLVE_RTOL = 1e-6


def _load(name):
    spec = importlib.util.spec_from_file_location(name, DEM / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


dem_data = _load("dem_data")


@pytest.fixture(scope="module")
def doc():
    return json.loads((DATA / "comparison.json").read_text())


@pytest.fixture(scope="module")
def csv_rows():
    with open(DATA / "comparison.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _num(s):
    return math.nan if s in ("", None) else float(s)


def test_every_case_and_reading_present(doc, csv_rows):
    assert doc["readings"] == list(READINGS)
    have = {(r["case"], r["reading"]) for r in doc["rows"]}
    want = {(c, rd) for c in dem_data.ALL_CASES for rd in READINGS}
    assert have == want
    assert {(r["case"], r["reading"]) for r in csv_rows} == want
    assert len(csv_rows) == len(doc["rows"])
    assert set(doc["cases"]) == set(dem_data.ALL_CASES)


def test_classes_allowed_and_states_numbered(doc):
    for (case, rd) in {(r["case"], r["reading"]) for r in doc["rows"]}:
        rows = [r for r in doc["rows"] if r["case"] == case and r["reading"] == rd]
        if rows[0]["model_class"] == "none":
            assert len(rows) == 1 and rows[0]["state"] == 0
            assert rows[0]["reason"], "a case without a state says why"
            assert rows[0]["strategy_status"] != "converged" or rows[0]["strategy_verdict"] is not None
        else:
            assert [r["state"] for r in rows] == list(range(1, len(rows) + 1))
            assert all(r["model_class"] in STATE_CLASSES for r in rows)
            for r in rows:
                assert (r["model_class"] == "flowing") == (r["reason"] == ""), (case, rd, r["state"])
        assert doc["cases"][case]["readings"][rd]["n_states"] == sum(r["state"] > 0 for r in rows)


def test_holdups_match_particle_count(doc):
    for r in doc["rows"]:
        meta = dem_data.load_case(r["case"])["meta"]
        m = meta["n_flow"] * math.pi / 6.0 / (meta["box"]["lx"] * meta["box"]["ly"])
        assert r["dem_holdup"] == pytest.approx(m, rel=1e-9)
        assert r["model_holdup"] == pytest.approx(m, rel=1e-9)
        if r["state"] > 0:
            # the model state carries the holdup it was asked for
            assert r["model_mean_nu"] * r["model_H"] == pytest.approx(m, rel=1e-5)


def test_dem_numbers_are_the_dem_data(doc):
    keys = {"slip": "slip_velocity", "surface_velocity": "surface_velocity", "mean_velocity": "mean_velocity",
            "bulk_nu": "bulk_nu", "mean_nu": "mean_nu"}
    for r in doc["rows"]:
        meta = dem_data.load_case(r["case"])["meta"]
        p = meta["parameters"]
        assert r["dem_verdict"] == meta["verdict"]
        assert (r["alpha_deg"], r["mu"], r["r"], r["mu_w"], r["r_w"]) == \
            (p["alpha_deg"], p["mu"], p["r"], p["mu_w"], p["r_w"])
        for q, k in keys.items():
            assert r[f"dem_{q}"] == pytest.approx(meta[k], rel=1e-12)
        assert r["dem_H"] == pytest.approx(meta["H"]["nu=0.01"], rel=1e-12)
        assert r["dem_flow_rate"] == pytest.approx(meta["holdup"] * meta["mean_velocity"], rel=1e-12)
        for q in ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "mean_nu", "H", "flow_rate"):
            mv, dv, rel = r[f"model_{q}"], r[f"dem_{q}"], r[f"rel_{q}"]
            if mv is None:
                assert rel is None
            else:
                assert rel == pytest.approx((mv - dv) / abs(dv), rel=1e-9, abs=1e-12)


def test_walls_mapped_as_stated(doc):
    cmp = _load("compare")
    for r in doc["rows"]:
        meta = dem_data.load_case(r["case"])["meta"]
        w = cmp.wall_parameters(meta)
        assert (r["s_hat"], r["d_hat"]) == pytest.approx((w["s_hat"], w["d_hat"]), rel=1e-12)
        if meta["parameters"]["wall"] == "flat":
            assert (r["s_hat"], r["d_hat"]) == (0.0, 10.0)  # the paper's figure 6 wall


def test_csv_matches_json(doc, csv_rows):
    for a, b in zip(doc["rows"], csv_rows):
        assert (a["case"], a["reading"], a["state"], a["model_class"]) == \
            (b["case"], b["reading"], int(b["state"]), b["model_class"])
        for q in ("model_slip", "model_surface_velocity", "model_bulk_nu", "model_H", "dem_slip"):
            x, y = a[q], _num(b[q])
            assert (x is None and math.isnan(y)) or y == pytest.approx(x, rel=1e-9)


def test_alpha_range_matches_dem_verdicts(doc):
    ar = doc["alpha_range"]
    assert set(ar) == set(dem_data.SWEEPS)
    mdoc = json.loads((DATA / "mappings.json").read_text())
    points = {c["case"]: c["points"] for c in mdoc["cases"]}
    for fam, names in dem_data.SWEEPS.items():
        for n in names:
            meta = dem_data.load_case(n)["meta"]
            assert ar[fam]["dem"][f"{meta['parameters']['alpha_deg']:g}"] == meta["verdict"]
        steady = sorted(float(a) for a, v in ar[fam]["dem"].items() if v == "steady")
        assert ar[fam]["dem_steady_alphas"] == steady
        for rd in READINGS:
            model = ar[fam]["model"][rd]
            assert set(ar[fam]["dem"]) <= set(model)
            # a 0.5 degree grid, without gaps, over the family's DEM angles +-1 degree
            alphas = sorted(float(a) for a in model)
            dem_alphas = sorted(float(a) for a in ar[fam]["dem"])
            assert alphas[0] == dem_alphas[0] - 1.0 and alphas[-1] == dem_alphas[-1] + 1.0
            assert np.allclose(np.diff(alphas), 0.5)
            for a, v in model.items():
                assert v["class"] in STATE_CLASSES + ("none",)
                assert len(v["kinds"]) == len(v["classes"])
                for cls, kind, mx in zip(v["classes"], v["kinds"], v["max_nu"]):
                    if cls == "flowing":   # dense and dilute told apart by the stated threshold
                        assert kind == ("flowing (dilute)" if mx < 0.3 else "flowing (dense)")
                    else:
                        assert kind == cls
            flowing = sorted(float(a) for a, v in model.items() if "flowing" in v["classes"])
            assert ar[fam]["model_flowing_alphas"][rd] == flowing
            # the entry at a DEM case's angle holds the census states the mapping study found there
            for n in names:
                alpha = dem_data.load_case(n)["meta"]["parameters"]["alpha_deg"]
                want = [pt["model_class"] for pt in points[n] if pt["grid"] == "angle" and pt["mapping"] == "chosen"
                        and pt["reading"] == rd and pt["alpha_deg"] == alpha and pt["model_class"] != "none"]
                assert model[f"{alpha:g}"]["classes"] == want


def test_every_run_states_its_variant_and_drift(doc, csv_rows):
    """comparison.csv's start, kn, seed and drift_per_100tau columns, from the DEM data (the drift
    recomputed here by a closed-form least-squares slope, not by dem_data's polyfit)."""
    for r, c in zip(doc["rows"], csv_rows):
        meta = dem_data.load_case(r["case"])["meta"]
        p = meta["parameters"]
        assert r["kn"] == p["kn"] and r["seed"] == p["seed"] and r["dt"] == p["dt"]
        assert r["start"] == meta.get("variant", {}).get("start", "rest")
        assert c["start"] == r["start"] and float(c["kn"]) == p["kn"] and int(c["seed"]) == p["seed"]
        ts = meta["timeseries"]
        w0, w1 = meta["profile_window"]
        t, u = np.array(ts["t"]), np.array(ts["u"])
        m = (t >= w0 - 1e-9) & (t <= w1 + 1e-9)
        tm, um = t[m], u[m]
        slope = float(((tm - tm.mean()) * (um - um.mean())).sum() / ((tm - tm.mean()) ** 2).sum())
        assert r["drift_per_100tau"] == pytest.approx(100 * slope / abs(um.mean()), rel=1e-6, abs=1e-12)
        assert _num(c["drift_per_100tau"]) == pytest.approx(r["drift_per_100tau"], rel=1e-9)
        assert r["dem_window"] == pytest.approx(w1 - w0)


def test_continued_runs_run_300_past_their_first_steady_pass(doc):
    for case in doc["cases"]:
        meta = dem_data.load_case(case)["meta"]
        if meta["verdict"] == "steady" and meta.get("first_steady_t") is not None:
            w0, w1 = meta["profile_window"]
            assert w0 == pytest.approx(meta["first_steady_t"]) and w1 - w0 >= 300 - 1e-6, case


def test_scenes_and_like_for_like_follow_from_the_data(doc):
    """Recomputed here from the DEM metadata and the rows: a run is like for like only on the sphere
    lattice, with a steady DEM state and a flowing model state with that wall; replicas share a scene."""
    for case, c in doc["cases"].items():
        meta = dem_data.load_case(case)["meta"]
        assert c["scene"] == case.split("_kn")[0].split("_dt")[0].split("_seed")[0].split("_box")[0].split("_from_")[0]
        flows = any(r["model_class"] == "flowing" for r in doc["rows"] if r["case"] == case)
        like = meta["parameters"]["wall"] == "lattice" and meta["verdict"] == "steady" and flows
        assert (c["like_for_like"]["verdict"] == "like for like") == like, case
        if meta["parameters"]["wall"] != "lattice":
            assert c["like_for_like"]["verdict"] != "like for like"
            assert c["like_for_like"]["reasons"]


def test_replicas_are_read_off_both_time_series(doc):
    for r in doc["replicas"]:
        a = dem_data.load_case(r["reference"])["meta"]["timeseries"]
        b = dem_data.load_case(r["run"])["meta"]["timeseries"]
        assert dem_data.scene_of(r["run"]) == dem_data.scene_of(r["reference"]) == r["scene"]
        for t, ua, ub in r["u_series"]:
            assert ua == pytest.approx(np.interp(t, a["t"], a["u"]), rel=1e-12)
            assert ub == pytest.approx(np.interp(t, b["t"], b["u"]), rel=1e-12)
        rel = [abs(ub - ua) / abs(ua) for _t, ua, ub in r["u_series"]]
        assert r["u_series_max_rel"] == pytest.approx(max(rel), rel=1e-12)


def test_mapping_study_covers_every_case_mapping_and_reading():
    mdoc = json.loads((DATA / "mappings.json").read_text())
    assert {c["case"] for c in mdoc["cases"]} == set(dem_data.ALL_CASES)
    assert mdoc["readings"] == ["derived", "printed", "printed_wall", "paper_fit"]
    for c in mdoc["cases"]:
        meta = dem_data.load_case(c["case"])["meta"]
        alpha = meta["parameters"]["alpha_deg"]
        at = {(pt["reading"], pt["mapping"]) for pt in c["points"] if pt["grid"] == "mapping"}
        n_map = len({pt["mapping"] for pt in c["points"] if pt["grid"] == "mapping"})
        assert len(at) == 4 * n_map and n_map >= 3
        assert all(pt["alpha_deg"] == alpha for pt in c["points"] if pt["grid"] == "mapping")
        angles = sorted({pt["alpha_deg"] for pt in c["points"] if pt["grid"] == "angle"})
        assert np.allclose(angles, alpha + np.array([-1.0, -0.5, 0.0, 0.5, 1.0]))
        # the distance is the stated one: the largest factor between model and DEM over five numbers
        for pt in c["points"]:
            if pt["worst_factor"] is not None:
                f = max(max(pt["numbers"][q] / c["dem"][q], c["dem"][q] / pt["numbers"][q])
                        for q in ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "H"))
                assert pt["worst_factor"] == pytest.approx(f, rel=1e-9)


def _dem_class_cases():
    """One DEM case per wall class (rods, sphere lattice, random base, flat) with a flowing state in the
    mapping study, the state to re-solve: (case, reading, mapping, state)."""
    mdoc = json.loads((DATA / "mappings.json").read_text())
    picked = {}
    for c in mdoc["cases"]:
        wall = dem_data.load_case(c["case"])["meta"]["parameters"]["wall"]
        if wall in picked or dem_data.scene_of(c["case"]) != c["case"]:
            continue
        for pt in c["points"]:
            if pt["grid"] == "mapping" and pt["model_class"] == "flowing" and pt["worst_factor"] is not None:
                picked[wall] = (c["case"], pt)
                break
    return picked


def test_one_state_per_wall_class_resolves_to_the_mapping_study():
    """For each wall class, one flowing state of mappings.json found again by a fresh census, its numbers
    measured again."""
    import warnings
    from bvp_chute.reproduce.states import record
    from bvp_chute.solve.census import census

    cmp = _load("compare")
    picked = _dem_class_cases()
    assert {"lattice", "random", "rods"} <= set(picked), sorted(picked)
    for wall, (case, pt) in picked.items():
        meta = dem_data.load_case(case)["meta"]
        sc = cmp.model_scene(meta, alpha_deg=pt["alpha_deg"], reading=pt["reading"]).with_(
            s_hat=pt["s_hat"], d_hat=pt["d_hat"])
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            c = census(sc, holdup=sc.holdup)
        st = c.states[pt["state"] - 1]
        assert st.verdict == pt["model_class"], (wall, case)
        got = cmp.state_numbers(record(st.solution))
        for q in ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "H"):
            assert got[q] == pytest.approx(pt["numbers"][q], rel=RESOLVE_RTOL), (wall, case, q)


def test_against_dem_section_is_generated_from_comparison_json(doc):
    """REPORT.md's "Against DEM" and the DEM README's comparison section are the text of comparison.json."""
    from bvp_chute.reproduce.report import wrap_markdown

    cmp = _load("compare")
    report = (ROOT / "validation" / "REPORT.md").read_text()
    body = "\n".join(wrap_markdown(cmp.report_section(doc).split("\n")))
    assert "\n" + body.rstrip("\n") + "\n" in "\n" + report + "\n" or report.rstrip("\n").endswith(body.rstrip("\n"))
    readme = (DEM / "README.md").read_text()
    assert cmp.readme_section(doc).rstrip("\n") in readme
    # and the statements it makes hold in the rows: every run is in its runs table, with its verdict
    for case, c in doc["cases"].items():
        assert f"| {case} | {c['scene']} | {c['variant']['start']} |" in body
    assert "matched exactly" not in body


def test_figures_exist():
    assert (FIGURES / "compare_alpha_range.png").is_file()
    for name in dem_data.ALL_CASES:
        v = dem_data.variant_of(name)
        if v["kn"] == 1.0 and v["dt"] == 1.0:
            assert (FIGURES / f"compare_{name}.png").is_file(), name


def test_no_machine_paths_in_committed_files():
    for p in (DATA / "comparison.json", DATA / "comparison.csv", DATA / "mappings.json", DATA / "mappings.csv",
              DEM / "compare.py", DEM / "mappings.py"):
        text = p.read_text()
        assert "/work/" not in text and "/tmp/" not in text and "/home/" not in text, p.name


def _resolve_row(doc, case, reading, state):
    rows = [r for r in doc["rows"] if r["case"] == case and r["reading"] == reading and r["state"] == state]
    assert len(rows) == 1, (case, reading, state)
    return rows[0]


def test_one_state_resolves_to_its_row(doc):
    """fig9's scene under ``derived``: its first state, found again by the census and measured again."""
    from bvp_chute.reproduce.states import solve_case

    cmp = _load("compare")
    row = _resolve_row(doc, "fig9_scene_m2.461", "derived", 1)
    assert row["source"] == "census"
    meta = dem_data.load_case("fig9_scene_m2.461")["meta"]
    sc = cmp.model_scene(meta, reading="derived")
    with np.errstate(all="ignore"):
        res = solve_case(sc, "derived", extras=False)
    rec = sorted(res.states, key=lambda r: r.height["0.01"])[0]
    got = cmp.state_numbers(rec)
    assert rec.verdict == row["model_class"]
    for q in ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "mean_nu", "H", "flow_rate"):
        assert got[q] == pytest.approx(row[f"model_{q}"], rel=RESOLVE_RTOL), q
    assert got["u_top"] == pytest.approx(row["model_u_top"], rel=RESOLVE_RTOL)


def test_transients_are_read_off_the_model_and_dem_series(doc):
    tr = json.loads((DATA / "transient.json").read_text())["dem"]
    assert {r["model_case"] for r in doc["transients"]} == set(tr)
    for r in doc["transients"]:
        s = tr[r["model_case"]]["main"]["series"]
        assert r["dem"], "each model transient has DEM runs of its scene beside it"
        for k, t in enumerate(r["times"]):
            if r["model"][k] is not None:
                assert r["model"][k] == pytest.approx(np.interp(t, s["t"], s["mean_velocity"]), rel=1e-12)
            for name, d in r["dem"].items():
                meta = dem_data.load_case(name)["meta"]
                assert meta["parameters"]["wall"] in ("rods", "lattice")
                assert d["holdup"] == pytest.approx(tr[r["model_case"]]["main"]["holdup"], rel=1e-2)
                if d["u"][k] is not None:
                    assert d["u"][k] == pytest.approx(np.interp(t, meta["timeseries"]["t"], meta["timeseries"]["u"]),
                                                      rel=1e-12)


def test_walton_flat_wall_census_finds_again_what_the_mapping_study_holds():
    """The wall class without a flowing state (Walton's flat wall): a fresh census at the paper's mapping
    finds, under each reading, the classes mappings.json records."""
    import warnings
    from bvp_chute.solve.census import census

    cmp = _load("compare")
    mdoc = json.loads((DATA / "mappings.json").read_text())
    case = next(c for c in mdoc["cases"] if c["case"] == "walton_fig6")
    meta = dem_data.load_case("walton_fig6")["meta"]
    for rd in ("derived", "printed", "printed_wall", "paper_fit"):
        want = [pt["model_class"] for pt in case["points"] if pt["grid"] == "mapping" and pt["reading"] == rd
                and pt["d_hat"] == 10.0 and pt["model_class"] != "none"]
        sc = cmp.model_scene(meta, reading=rd)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            got = [st.verdict for st in census(sc, holdup=sc.holdup).states]
        assert got == want, rd
        assert "flowing" not in got
