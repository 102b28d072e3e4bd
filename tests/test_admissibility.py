"""Is a converged state a flow?  The classes flowing / near_packed / plug / nonphysical, and what they change.

The classifier is tested twice: on analytic stand-in profiles (so each criterion is seen to
fire, and not to fire, by construction) and on solved states of the paper's scenes.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bvp_chute import ModelOptions, SolverOptions, solve
from bvp_chute.solve.admissibility import (JAM_GAP, NEAR_PACKED_GAPS, NEAR_PACKED_SHARE, OUTSIDE_TOL,
                                          PLUG_HOLDUP_SHARE, PLUG_VELOCITY_SHARE, classify, jamming_fraction)
from bvp_chute.solve.census import census
from bvp_chute.cli import main
from bvp_chute.model import NU_M
from bvp_chute.solve.problem import Problem
from bvp_chute.model.scenes import BUILTIN

#: the reading the project used before named readings existed; figure 3 has a plug under it
OLD = ModelOptions(b_reading="linear", b_length="sigma")
GL_X, GL_W = np.polynomial.legendre.leggauss(6)


class _Stub:
    """A profile in the overburden layout (s = x, N = N0 e^-x) given by formulas, for the classifier."""

    def __init__(self, P, phi, u, X=25.0, n=400, top_share=None):
        self.P, self._phi, self._u = P, phi, u
        self.s = np.linspace(0.0, X, n)
        self.top_share = top_share

    def states(self, s):
        s = np.asarray(s, dtype=float)
        N = self.P.N0 * np.exp(-s)
        if self.top_share is not None:          # pretend a share of the holdup sits above the domain
            N = N + self.top_share * self.P.N0 * (s >= self.s[-1])
        h = 1e-6
        return dict(eta=s, deta=np.ones_like(s), u=self._u(s), du=(self._u(s + h) - self._u(s - h)) / (2 * h),
                    phi=self._phi(s), q=np.zeros_like(s), N=N)

    def gauss(self):
        lo, hi = self.s[:-1], self.s[1:]
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        return (mid[:, None] + half[:, None] * GL_X).ravel(), (half[:, None] * GL_W).ravel()

    def node_states(self):
        return self.states(self.s)

    def gauss_states(self):
        pts, wts = self.gauss()
        return pts, wts, self.states(pts)


def _phi_of_gap(z):
    """phi = ln(nu/(nu_m - nu)) for a packing gap z = 1 - nu/nu_m."""
    return math.log((1 - z) / z)


@pytest.fixture(scope="module")
def P9():
    return Problem.from_scene(BUILTIN["fig9"])


def test_a_smooth_sheared_layer_is_flowing(P9):
    pr = _Stub(P9, phi=lambda s: -1.0 - 0.1 * s, u=lambda s: 1.0 + s)
    a = classify(pr)
    assert a.verdict == "flowing" and a.reasons == ()
    assert a.slip_velocity == pytest.approx(1.0) and a.jammed_holdup_share == 0.0


def test_negative_slip_is_nonphysical(P9):
    a = classify(_Stub(P9, phi=lambda s: -1.0 + 0 * s, u=lambda s: -0.2 + s))
    assert a.verdict == "nonphysical" and "up the slope" in a.reasons[0]
    assert a.wall_shear_work < 0


def test_a_falling_velocity_is_nonphysical(P9):
    a = classify(_Stub(P9, phi=lambda s: -1.0 + 0 * s, u=lambda s: 1.0 + s - 2 * np.maximum(s - 20, 0)))
    assert a.verdict == "nonphysical" and any("shear rate" in r for r in a.reasons) and a.min_shear_rate < 0


def test_material_above_the_domain_is_nonphysical(P9):
    a = classify(_Stub(P9, phi=lambda s: -1.0 + 0 * s, u=lambda s: 1.0 + s, top_share=0.5))
    assert a.outside_share == pytest.approx(0.5, rel=1e-6) and a.verdict == "nonphysical"
    ok = classify(_Stub(P9, phi=lambda s: -1.0 + 0 * s, u=lambda s: 1.0 + s, top_share=0.1 * OUTSIDE_TOL))
    assert ok.verdict == "flowing"


@pytest.mark.parametrize("du_share,expect", [(0.2 * PLUG_VELOCITY_SHARE, "plug"), (3 * PLUG_VELOCITY_SHARE, "near_packed")])
def test_a_jammed_block_is_a_plug_only_if_it_barely_shears(P9, du_share, expect):
    """nu within 1e-7 of nu_m for x in [3, 25] (most of the holdup: N falls as e^-x); the block
    carries ``du_share`` of the velocity increase."""
    gap_in, gap_out = 1e-7, 0.1
    phi = lambda s: np.where(s > 3, _phi_of_gap(gap_in), _phi_of_gap(gap_out))   # noqa: E731
    # velocity: 1 at the wall, +1 over the sheared layer, + du_share/(1 - du_share) over the block
    blk = du_share / (1 - du_share)
    u = lambda s: 1.0 + np.minimum(s, 3) / 3 + blk * np.maximum(s - 3, 0) / 22   # noqa: E731
    a = classify(_Stub(P9, phi=phi, u=u))
    assert a.jammed_velocity_share == pytest.approx(du_share, rel=0.02)
    assert a.min_packing_gap == pytest.approx(gap_in, rel=1e-6)
    assert a.verdict == expect           # a sheared block that close to nu_m is near-packed, not a flow
    if expect == "plug":
        assert "jammed region" in a.reasons[0]
    else:
        assert "near-packed" in a.reasons[0] and a.near_packed_shares[NEAR_PACKED_GAPS[-1]] > NEAR_PACKED_SHARE


@pytest.mark.parametrize("gap,share,expect", [(5e-3, 0.8, "near_packed"), (5e-3, 0.2, "flowing"),
                                              (2e-2, 0.8, "flowing")])
def test_a_sheared_column_near_packing_is_near_packed_by_the_share_of_its_holdup(P9, gap, share, expect):
    """A column at packing gap ``gap`` holding ``share`` of the holdup, sheared uniformly (far from a
    plug); the rest at gap 0.3.  The shares within 1 %, 0.1 % and 0.01 % of nu_m are what was built."""
    nu_in = NU_M * (1 - gap)
    x_in = share * P9.holdup / nu_in          # the first x_in of the layout (deta = 1 there): int nu = share m
    phi = lambda s: np.where(s < x_in, _phi_of_gap(gap), _phi_of_gap(0.3))   # noqa: E731
    a = classify(_Stub(P9, phi=phi, u=lambda s: 1.0 + s, n=2001))
    sh = a.near_packed_shares
    inside = share if gap < NEAR_PACKED_GAPS[0] else 0.0
    assert sh[NEAR_PACKED_GAPS[0]] == pytest.approx(inside, abs=2e-3)
    assert sh[NEAR_PACKED_GAPS[1]] == 0.0 and sh[NEAR_PACKED_GAPS[2]] == 0.0
    assert a.verdict == expect
    assert a.numbers()["near_packed_shares"]["0.01"] == sh[NEAR_PACKED_GAPS[0]]


def test_jamming_fraction_of_frictional_spheres():
    assert jamming_fraction(0.0) == pytest.approx(0.639)
    vals = [jamming_fraction(m) for m in (0.0, 0.05, 0.1, 0.3, 0.5, 1.0, 5.0)]
    assert all(a >= b for a, b in zip(vals, vals[1:])) and vals[-1] == vals[-2]
    assert all(v < NU_M for v in vals)


# ---------------------------------------------------------------------------
# solved states
# ---------------------------------------------------------------------------
def test_figure_3_plug_is_classified_with_its_numbers():
    """Figure 3, s_hat = 0.4, holdup 8, linear/sigma/sigma0_over_d: nu within 1e-6 of nu_m in the
    upper half, a rigid block on a sheared wall layer."""
    sc = BUILTIN["fig3_s0.4"].with_(height=None, holdup=8.0, model=OLD)
    s = solve(sc, SolverOptions(continuation=False), guess="dense_cold")
    assert s.status == "converged" and not s.success and s.verdict == "plug"
    a = s.admissibility
    assert a.jammed_holdup_share >= PLUG_HOLDUP_SHARE and a.jammed_velocity_share < PLUG_VELOCITY_SHARE
    assert a.min_packing_gap < JAM_GAP and "plug" in s.message
    # recompute the shares from the node arrays (trapezoid), independently of the classifier
    jam = (1 - s.nu / NU_M) < JAM_GAP
    both = jam[1:] & jam[:-1]
    dm = 0.5 * (s.nu[1:] + s.nu[:-1]) * np.diff(s.eta)
    du = np.diff(s.u)
    assert dm[both].sum() / s.holdup == pytest.approx(a.jammed_holdup_share, abs=0.02)
    assert du[both].sum() / (s.u[-1] - s.u[0]) == pytest.approx(a.jammed_velocity_share, abs=0.01)
    # no flow numbers at the top level, the candidate keeps them; the profile is kept
    d = s.summary()
    assert d["slip_velocity"] is None and d["regime"] is None and d["height"]["0.01"] is None
    assert d["candidate"]["slip_velocity"] > 0 and d["admissibility"] == "plug"
    assert d["admissibility_numbers"]["jammed_holdup_share"] == a.jammed_holdup_share
    assert s.eta.size == s.nodes and math.isnan(s.slip_velocity)


def test_a_failed_height_target_carries_no_flow_numbers():
    """Figure 9's parameters asked for H(1e-2) = 23 under the derived reading: the holdup
    continuation stops before the target; nothing of the state it reached is a flow number."""
    sc = BUILTIN["fig9"].with_(holdup=None, height=23.0)
    s = solve(sc, SolverOptions(time_budget=1e6), search="starts")   # no wall-clock budget: the same stop on any load
    assert not s.success and s.status == "continuation_failed"
    d = s.summary()
    for k in ("slip_velocity", "surface_velocity", "flow_rate", "max_nu", "regime", "wall_nu"):
        assert d[k] is None, k
    assert all(v is None for v in d["height"].values()) and all(v is None for v in d["mean_nu"].values())
    assert d["holdup"] is None and s.eta.size == 0 and s.profiles is None
    cand = d["candidate"]
    assert cand is not None and cand["holdup"] > 0 and cand["slip_velocity"] > 0
    assert "height target" in s.message
    json.dumps(d)


def test_figure_10_under_paper_fit_stays_a_flow():
    s = solve(BUILTIN["fig10"].with_(model=ModelOptions.preset("paper_fit")), guess="dense")
    assert s.success and s.verdict == "flowing" and s.regime == "dense"
    assert round(s.height[1e-3], 1) == 14.0 and round(s.mean_nu[1e-3], 3) == 0.444


def _summary(out):
    return json.loads((out / "summary.json").read_text())


def test_an_up_slope_flow_is_not_a_success(tmp_path, monkeypatch, capsys):
    """Figure 9's scene at 25 deg under the printed reading: the only states have u_w < 0."""
    monkeypatch.chdir(tmp_path)
    assert main(["scenes", "fig9"]) == 0
    text = capsys.readouterr().out.replace("alpha_deg = 20.7", "alpha_deg = 25.0")
    (tmp_path / "f25.toml").write_text(text)
    rc = main(["solve", "f25.toml", "--reading", "printed_wall", "--out", "o"])
    out = capsys.readouterr().out
    d = _summary(tmp_path / "o")
    assert rc == 1 and d["success"] is False and d["admissibility"] == "nonphysical"
    assert d["slip_velocity"] is None and d["candidate"]["slip_velocity"] < 0
    assert "nonphysical" in out and (tmp_path / "o" / "profile.png").exists()
    assert len((tmp_path / "o" / "profile.csv").read_text().splitlines()) > 10     # the profile is kept
    assert d["model"]["reading"] == "printed_wall"


@pytest.mark.slow
def test_an_up_slope_flow_is_not_counted_by_all(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["scenes", "fig9"]) == 0
    text = capsys.readouterr().out.replace("alpha_deg = 20.7", "alpha_deg = 25.0")
    (tmp_path / "f25.toml").write_text(text)
    rc = main(["solve", "f25.toml", "--reading", "printed_wall", "--all", "--out", "a"])
    out = capsys.readouterr().out
    assert rc == 1 and "0 distinct flowing steady state(s)" in out and "nonphysical" in out
    for sub in sorted((tmp_path / "a").glob("state_*")):
        d = _summary(sub)
        assert d["success"] is False and d["candidate"]["slip_velocity"] <= 0


@pytest.mark.slow
@pytest.mark.parametrize("reading", ["derived", "printed", "printed_wall", "paper_fit"])
@pytest.mark.parametrize("alpha", [24.0, 25.0])
def test_no_preset_reports_a_success_with_negative_slip(reading, alpha, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["scenes", "fig9"]) == 0
    text = capsys.readouterr().out.replace("alpha_deg = 20.7", f"alpha_deg = {alpha}")
    (tmp_path / "f.toml").write_text(text)
    rc = main(["solve", "f.toml", "--reading", reading, "--out", "o"])
    d = _summary(tmp_path / "o")
    assert (rc == 0) == d["success"]
    if rc == 0:
        assert d["slip_velocity"] > 0
    main(["solve", "f.toml", "--reading", reading, "--all", "--out", "a"])
    for sub in (tmp_path / "a").glob("state_*"):
        d = _summary(sub)
        assert not d["success"] or d["slip_velocity"] > 0


def test_figure_3_walls_at_holdup_8_are_a_near_packed_column_not_a_flow(tmp_path, capsys):
    """The case that decided the near-packed rule: figure 3's walls (s_hat 0.4) at holdup 8 under
    linear/sigma/sigma0_over_d.  Of its two steady states one is a plug; the other shears
    throughout (no plug) but holds 74 % of its holdup within 1 % of nu_m and 56 % within 0.1 %
    (0.7431 and 0.5636 on 200,000 re-stepped points).
    Census and collocation class it near_packed, the shares recomputed from the collocation nodes
    agree, and ``chute census`` does not call it a flow (exit 1)."""
    sc = BUILTIN["fig3_s0.4"].with_(height=None, holdup=8.0, model=OLD)
    c = census(sc)
    assert sorted(s.verdict for s in c.states) == ["near_packed", "plug"]
    st = next(s for s in c.states if s.verdict == "near_packed")
    sh = st.near_packed_shares
    assert sh[1e-2] == pytest.approx(0.743, abs=0.005) and sh[1e-3] == pytest.approx(0.564, abs=0.005)
    assert sh[1e-2] >= NEAR_PACKED_SHARE > sh[1e-2] / 3          # not a borderline case
    sol = st.solution
    assert sol.status == "converged" and not sol.success and sol.verdict == "near_packed"
    a = sol.admissibility
    assert a.jammed_velocity_share >= PLUG_VELOCITY_SHARE or a.jammed_holdup_share < PLUG_HOLDUP_SHARE
    for g in NEAR_PACKED_GAPS:
        assert a.near_packed_shares[g] == pytest.approx(sh[g], abs=0.003)
    # the 1 % share from the node arrays (trapezoid), independently of both classifiers
    near = (1 - sol.nu / NU_M) < NEAR_PACKED_GAPS[0]
    both = near[1:] & near[:-1]
    dm = 0.5 * (sol.nu[1:] + sol.nu[:-1]) * np.diff(sol.eta)
    assert dm[both].sum() / sol.holdup == pytest.approx(sh[1e-2], abs=0.02)
    d = sol.summary()
    assert d["admissibility"] == "near_packed" and set(d["admissibility_numbers"]["near_packed_shares"]) == \
        {"0.01", "0.001", "0.0001"}
    # the command line: no flowing state at this holdup, so exit 1; the shares in every state
    from bvp_chute.io.scenefile import to_toml
    f = tmp_path / "fig3_walls.toml"
    f.write_text(to_toml(sc))
    rc = main(["census", str(f), "--out", str(tmp_path / "c"), "--json"])
    res = json.loads(capsys.readouterr().out)["result"]
    assert rc == 1 and res["n_flowing"] == 0
    classes = {s["class"]: s for s in res["states"]}
    assert set(classes) == {"near_packed", "plug"}
    assert classes["near_packed"]["near_packed_shares"]["0.01"] == pytest.approx(sh[1e-2], rel=1e-12)
