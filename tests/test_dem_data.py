"""Consistency of the committed DEM chute-flow data (validation/dem/data); no LAMMPS.

The data come from validation/dem/run_case.py and analyse.py (see validation/dem/README.md).
These tests fail, not skip, when the data folder or a listed case is missing.
"""
from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DEM = ROOT / "validation" / "dem"
DATA = DEM / "data"

REQUIRED = ["name", "status", "verdict", "parameters", "n_flow", "box", "holdup",
            "holdup_from_profile", "centres_counted_fraction", "profile_window",
            "steady_window", "verdict_evidence", "t_end", "H", "bulk_nu", "mean_velocity",
            "slip_velocity", "surface_velocity", "wall_clock_s", "lammps_version",
            "command", "timeseries", "definitions", "bin_width"]
REQUIRED_PARAMS = ["alpha_deg", "r", "r_w", "mu", "mu_w", "wall", "wall_geometry", "d_hat",
                   "s_hat", "kn", "kt", "dt", "damping", "effective_mass_wall"]
#: the exact-slab binning makes the integral of nu equal the counted holdup; the CSV keeps
#: 6 significant digits, so the two agree to far better than this
INTEGRAL_RTOL = 2e-3


def _load_module():
    spec = importlib.util.spec_from_file_location("dem_data", DEM / "dem_data.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


dem_data = _load_module()


def all_cases() -> list[str]:
    return list(dem_data.ALL_CASES)


def test_data_folder_and_listed_cases_exist():
    assert DATA.is_dir(), f"{DATA} is missing"
    for name in dem_data.CASES:
        assert (DATA / f"{name}.csv").is_file(), name
        assert (DATA / f"{name}.json").is_file(), name
    # the bumpy-base sweeps of the issue (mu = 0 and 0.1) are there, with several angles
    for fam in ("bumpy_mu0", "bumpy_mu0.1"):
        assert len(dem_data.SWEEPS.get(fam, [])) >= 3, fam


@pytest.mark.parametrize("name", all_cases())
def test_required_keys(name):
    case = dem_data.load_case(name)
    meta = case["meta"]
    missing = [k for k in REQUIRED if k not in meta]
    assert not missing, missing
    missing = [k for k in REQUIRED_PARAMS if k not in meta["parameters"]]
    assert not missing, missing
    assert meta["name"] == name
    assert "LAMMPS" in meta["lammps_version"]
    assert meta["command"].startswith("python validation/dem/run_case.py")


@pytest.mark.parametrize("name", all_cases())
def test_holdup_matches_particle_count(name):
    meta = dem_data.load_case(name)["meta"]
    lx, ly = meta["box"]["lx"], meta["box"]["ly"]
    m = meta["n_flow"] * math.pi / 6.0 / (lx * ly)
    assert meta["holdup"] == pytest.approx(m, rel=1e-9)
    assert meta["holdup"] == pytest.approx(meta["holdup_target"], rel=1e-3)


@pytest.mark.parametrize("name", all_cases())
def test_nu_integral_reproduces_holdup(name):
    case = dem_data.load_case(name)
    meta = case["meta"]
    eta, nu = case["eta"], case["nu"]
    de = np.diff(eta)
    assert np.allclose(de, meta["bin_width"], atol=1e-6), "bins not uniform"
    integral = float(np.sum(nu) * meta["bin_width"])
    counted = meta["holdup"] * meta["centres_counted_fraction"]
    assert integral == pytest.approx(counted, rel=INTEGRAL_RTOL)
    if meta["status"] == "steady":
        # nothing escaped the binned range in a steady flow
        assert meta["centres_counted_fraction"] > 0.99
        assert integral == pytest.approx(meta["holdup"], rel=0.01)


@pytest.mark.parametrize("name", all_cases())
def test_profile_columns_consistent(name):
    case = dem_data.load_case(name)
    # a thin slab through a close-packed layer can exceed 0.74, never the densest
    # packing of discs in a plane cut, pi / (2 sqrt 3) = 0.9069
    assert np.all(case["nu"] >= 0) and np.all(case["nu"] < math.pi / (2 * math.sqrt(3)))
    ok = np.isfinite(case["T"])
    assert ok.sum() > 5
    assert np.allclose(case["k"][ok], 1.5 * case["T"][ok], rtol=1e-4, atol=1e-9)
    assert np.allclose(case["w"][ok], np.sqrt(case["k"][ok]), rtol=1e-4, atol=1e-9)
    assert np.all(case["T"][ok] >= 0)
    for col in ("nu_se", "u_se", "T_se"):
        v = case[col][np.isfinite(case[col])]
        assert np.all(v >= 0), col


@pytest.mark.parametrize("name", all_cases())
def test_verdict_and_steady_window(name):
    meta = dem_data.load_case(name)["meta"]
    assert meta["verdict"] in ("steady", "stopped", "accelerating", "transient")
    ev = meta["verdict_evidence"]
    assert ev, "a verdict needs its evidence"
    if meta["verdict"] == "steady":
        t0, t1 = meta["steady_window"]
        assert t1 - t0 >= 100.0 - 1e-6
        assert 0 <= t0 < t1 <= meta["t_end"] + 1e-6
        assert meta["profile_window"] == meta["steady_window"]
        st = meta["steady_test"]
        for k in ("u_last", "ke_last", "u_prev", "ke_prev"):
            assert st[k]["flat"], k
            cap = st[k].get("cap", 0.05)
            assert cap <= 0.10
            assert abs(st[k]["drift"]) <= cap * abs(st[k]["mean"]) + 1e-12, k
            assert abs(st[k]["drift"]) <= max(2 * st[k]["drift_se"], 0.01 * abs(st[k]["mean"])) + 1e-12, k
        # independent look at the stored time series: the mean velocity over the two
        # halves of the steady window agree within 10 %
        ts = meta["timeseries"]
        t, u = np.array(ts["t"]), np.array(ts["u"])
        a = u[(t >= t0) & (t < 0.5 * (t0 + t1))].mean()
        b = u[(t >= 0.5 * (t0 + t1)) & (t <= t1)].mean()
        assert abs(b - a) <= 0.10 * abs(0.5 * (a + b))
        assert meta["mean_velocity"] == pytest.approx(0.5 * (a + b), rel=0.05)
    else:
        assert meta["steady_window"] is None
        assert meta["status"] != "steady"
    if meta["verdict"] == "stopped":
        assert ev["stopped"] and ev["ke_max"] < ev["ke_tol"]
    if meta["verdict"] == "accelerating":
        if "whole" in ev:  # stopped early by the accelerating test
            assert ev["accelerating"] and ev["whole"]["drift"] > 0.10 * ev["whole"]["mean"]
            assert ev["drift_ratio"] >= 0.9
            assert ev["window_before"]["drift"] > 2 * ev["window_before"]["drift_se"]
        else:  # at the time limit: a significant rise that did not slow over 2 windows
            ac = ev["accelerating_test"]
            assert ac["accelerating"] and ac["drift_ratio"] >= 0.9
            assert ac["whole"]["drift"] > 3 * ac["whole"]["drift_se"]
            assert not ac["whole"]["flat"]
        ts = meta["timeseries"]
        t, u = np.array(ts["t"]), np.array(ts["u"])
        # the stored time series rises over the last window
        t1 = meta["t_end"]
        assert u[t > t1 - 10].mean() > u[(t > t1 - 100) & (t < t1 - 90)].mean()


def test_sweep_verdicts_ordered_in_alpha():
    """Along a sweep: stopped below steady below accelerating (transient runs skipped)."""
    rank = {"stopped": 0, "steady": 1, "accelerating": 2}
    for fam, names in dem_data.SWEEPS.items():
        seq = [(dem_data.load_case(n)["meta"]["parameters"]["alpha_deg"],
                dem_data.load_case(n)["meta"]["verdict"]) for n in names]
        ranks = [rank[v] for _, v in sorted(seq) if v in rank]
        assert ranks == sorted(ranks), (fam, seq)


def test_stiffness_check():
    st = json.loads((DATA / "stiffness.json").read_text())
    factors = sorted(r["kn_factor"] for r in st["runs"])
    assert factors == [0.5, 1.0, 2.0]
    for r in st["runs"]:
        assert r["verdict"] == "steady", r["name"]
        assert (DATA / f"{r['name']}.json").is_file()


def test_restitution_check():
    res = json.loads((DATA / "restitution.json").read_text())
    kinds = {r["kind"] for r in res["collisions"]}
    assert {"flow-flow", "flow-rod", "flow-flat", "flow-frozen-sphere", "flow-lattice-sphere"} <= kinds
    for r in res["collisions"]:
        assert r["measured_e_mean"] == pytest.approx(r["asked_e"], abs=0.01), r["kind"]
        assert r["steps_per_contact"] > 20


def _load(name):
    spec = importlib.util.spec_from_file_location(name, DEM / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    import sys
    sys.path.insert(0, str(DEM))
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(DEM))
    return mod


STARTS = sorted((DATA / "starts").glob("*.json"))


@pytest.mark.parametrize("path", STARTS, ids=[p.stem for p in STARTS])
def test_a_start_from_a_model_state_places_spheres_that_do_not_overlap(path):
    """run_case.initial_from_model (numpy only): the spheres of a start from a model state do not overlap
    (periodic in x and y), sit above the wall tops, carry the DEM's exact count, and their layers follow
    the model's cumulative holdup wherever the model is denser than the closest stacking allows not."""
    rc = _load("run_case")
    cases = _load("cases")
    start = json.loads(path.read_text())
    c = cases.make_case(start["case"], start=start["label"])
    ref = rc.wall_reference(c)
    pos, vel, info = rc.initial_from_model(c, ref["eta0"], start, np.random.default_rng(1996))
    assert pos.shape == (c["n_flow"], 3) and vel.shape == (c["n_flow"], 3)
    d = pos[:, None, :] - pos[None, :, :]
    d[..., 0] -= c["lx"] * np.round(d[..., 0] / c["lx"])
    d[..., 1] -= c["ly"] * np.round(d[..., 1] / c["ly"])
    r = np.sqrt((d ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    assert r.min() >= 1.0 - 1e-9, r.min()
    assert (pos[:, 2] - ref["eta0"]).min() >= 0.5
    # the holdup below each layer's height against the model's cumulative holdup there
    eta, nu = np.asarray(start["eta"]), np.asarray(start["nu"])
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (nu[1:] + nu[:-1]) * np.diff(eta))])
    cum *= c["holdup"] / cum[-1]
    z = np.sort(np.unique(np.round(pos[:, 2], 9)))
    v_sphere = math.pi / 6 / (c["lx"] * c["ly"])
    for k, zk in enumerate(z[:-1]):
        below = np.sum(pos[:, 2] < zk - 1e-9) + 0.5 * np.sum(np.abs(pos[:, 2] - zk) < 1e-9)
        m_dem = below * v_sphere
        m_model = float(np.interp(zk - ref["eta0"], eta, cum))
        # a layer sits at the model's height of its middle unless the packing rule lifted it
        if z[k] - (z[k - 1] if k else ref["eta0"] + 0.5) > info["layer_spacing_min"] + 1e-6:
            assert m_dem == pytest.approx(m_model, abs=0.5 * info["layer_holdup"] + 1e-9)
    # the mean down-slope velocity is the model's u at the spheres' heights
    h = pos[:, 2] - ref["eta0"]
    assert vel[:, 0].mean() == pytest.approx(np.interp(h, eta, start["u"]).mean(), abs=1e-9)
    assert abs(vel[:, 1].mean()) < 1e-9 and abs(vel[:, 2].mean()) < 1e-9


def test_runs_from_a_model_state_record_the_state_they_started_from():
    for name in dem_data.ALL_CASES:
        meta = dem_data.load_case(name)["meta"]
        v = dem_data.variant_of(name)
        if v["start"] == "rest":
            continue
        st = meta["initial_state"]
        start = json.loads((DATA / "starts" / f"{dem_data.scene_of(name)}_{v['start']}.json").read_text())
        assert st["model_label"] == start["label"] == v["start"] == meta["variant"]["start"]
        assert st["model_holdup"] == pytest.approx(meta["holdup"], rel=1e-12)


def test_trapped_spheres_where_recorded():
    for name in dem_data.ALL_CASES:
        meta = dem_data.load_case(name)["meta"]
        if "spheres_below_eta0" in meta:
            n = meta["spheres_below_eta0"]
            assert 0 <= n <= meta["n_flow"]
            # a sphere centred below the wall tops holds at most its whole volume below them, at least half
            v = math.pi / 6 / (meta["box"]["lx"] * meta["box"]["ly"])
            if meta["parameters"]["wall"] == "lattice":
                assert n > 0
                assert 0.5 * n * v * 0.9 <= meta["holdup_below_eta0"] <= n * v * 1.1 + 1e-9
