"""The §5 iterative scheme (bvp_chute.paper_scheme) and its cross-check with collocation.

Agreement bound.  The scheme is second order in 1/n (measured: observed order 2.00 for
n = 50..1600 on fig9 and fig10, validation/results/paper_scheme_grid_refinement.md), with
relative errors of slip, surface velocity, flow rate and wall w of 1.3e-5..5e-5 at n = 400
(iteration converged to 1e-10) and up to 3.3e-3 at n = 50.  At n = 150 and the paper's
stopping rule (1e-4 relative change, which with Theta = 0.7 leaves an iteration error of
order 1e-4) the measured differences are 0.5e-4..2.7e-4, so the tests use 1e-3, a bound
that a missing F0 in (54), a wrong wall row or a misplaced node in (61) all break (they
change those scalars by 1e-2 and more, section D of paper_scheme_report.md).  With the
iteration converged (tol 1e-10) at n = 400 the bound is 1e-4: twice the largest measured
grid error there (5.04e-5), so a bias of a few 1e-4 anywhere is caught.
"""
import math
import warnings

import numpy as np
import pytest

from bvp_chute import ModelOptions, solve
from bvp_chute.studies.crosscheck import compare, crosscheck
from bvp_chute.model import B_of, wall_constants
from bvp_chute.studies.paper_scheme import (EXPECTED_ORDER, PRINTABLE, PaperOptions, Model, _overburden,
                                    w_system, cosine_grid, solve_paper)
from bvp_chute.solve.problem import Problem
from bvp_chute.model.scenes import BUILTIN

AGREE = 1e-3


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


@pytest.fixture(scope="module")
def coll():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return {n: solve(BUILTIN[n], guess="dilute") for n in ("fig9", "fig10")}


@pytest.fixture(scope="module")
def paper():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return {n: solve_paper(BUILTIN[n], guess="dilute") for n in ("fig9", "fig10")}


def test_cosine_grid_is_53():
    e = cosine_grid(10.0, 5)
    assert np.allclose(e, 5.0 * (1 - np.cos(np.arange(5) * np.pi / 4)))
    assert e[0] == 0 and e[-1] == pytest.approx(10.0)
    h = np.diff(cosine_grid(20.0, 150))
    assert h[0] == pytest.approx(h[-1]) and h[0] < h[74] / 50        # dense at both ends


def test_slip_matches_the_generated_wall_condition():
    """(61) as derived (49): the scheme's slip, the generated bc function's and (49) written out
    here from the wall constants and F0, F1 agree."""
    P = Problem.from_scene(BUILTIN["fig10"])
    sc = P.scene
    wc = wall_constants(sc.s_hat, sc.d_hat, sc.r_w, sc.mu_w, sc.model)
    M = Model(P)
    bc = P.functions("overburden")[2]
    for nu in (0.02, 0.2, 0.5):
        c = M.coef(np.array([nu]))
        w = math.sqrt(P.N0 / c["G"][0])
        ya = np.array([0.0, 0.0, math.log(nu / (0.644 - nu)), 0.0])
        in_bc = -bc(ya, ya)[1]                          # residual 1 is u_a - slip, here with u_a = 0
        G2 = wc.g2a + wc.g2b * B_of(nu, c["chi"][0], wc)
        by_hand = 2 * w / (3 * wc.G1) * (1 - 1.5 * nu * c["F0"][0] * G2 / c["F1"][0]) * P.tan_a
        assert M.slip(nu, w) == pytest.approx(in_bc, rel=1e-12)
        assert M.slip(nu, w) == pytest.approx(by_hand, rel=1e-12)
    assert B_of(0.2, 1.0, wc) > 0


def test_w_system_is_the_conservative_second_difference():
    """Rows of (55): exact for w linear when the source vanishes; the printed (58) is not."""
    P = Problem.from_scene(BUILTIN["fig9"])
    M = Model(P)
    eta = cosine_grid(10.0, 30)
    nu = np.full(30, 1e-300)                    # N -> 0: pure conduction with k = k3(0) w^2
    w = np.ones(30)
    ab, _ = w_system(M, eta, nu, w, 0.0, frozenset())
    lin = 1.0 + 0.1 * eta
    y = ab[1] * lin
    y[:-1] += ab[0, 1:] * lin[1:]
    y[1:] += ab[2, :-1] * lin[:-1]
    assert np.max(np.abs(y[1:-1])) < 1e-12 * np.max(np.abs(ab))
    ab2, _ = w_system(M, eta, nu, w, 0.0, frozenset({"57"}))
    y2 = ab2[1] * lin
    y2[:-1] += ab2[0, 1:] * lin[1:]
    y2[1:] += ab2[2, :-1] * lin[:-1]
    assert np.max(np.abs(y2[1:-1])) > 1e-3


@pytest.mark.parametrize("name", ["fig9", "fig10"])
def test_converges_with_holdup_fixed_and_tracks_history(paper, name):
    r = paper[name]
    assert r.status == "converged" and r.success
    h = r.history
    assert h["holdup"].size == h["residual"].size == h["change"].size == r.iterations
    # no drift hidden behind the stopping rule: on the final grid the holdup on [0, H]
    # settles on m (what is missing early sits above H, N_n > 0) and the state's tail is
    # negligible at the end
    last = h["holdup"][-r.restarts[-1][2]:]
    assert np.all(np.diff(np.abs(last - r.holdup_target))[-3:] <= 0)
    assert abs(r.holdup - r.holdup_target) < 1e-8 * r.holdup_target
    assert h["tail_mass"][-1] < 1e-8 * r.holdup_target
    assert r.residual < 1e-5 and h["change"][-1] < 1e-4
    assert r.tail_ratio <= 1e-9                                   # free surface reached
    assert r.surface_velocity > r.slip_velocity > 0


@pytest.mark.parametrize("name", ["fig9", "fig10"])
def test_agrees_with_collocation(paper, coll, name):
    c = compare(paper[name], coll[name])
    for k, v in c["scalars"].items():
        assert abs(v["rel"]) < AGREE, (k, v)
    for k, v in c["profiles"].items():
        assert v["max_rel"] < AGREE, (k, v)


#: measured relative error at n = 400 (iteration to 1e-10): at most 5.04e-5 (fig9 flow rate)
TIGHT_N, TIGHT = 400, 1e-4


@pytest.mark.parametrize("name", ["fig9", "fig10"])
def test_agrees_with_collocation_to_the_grid_error(coll, name):
    """With the iteration converged, the difference is the O(n^-2) grid error alone."""
    r = solve_paper(BUILTIN[name], PaperOptions(n=TIGHT_N, tol=1e-10), guess="dilute")
    c = compare(r, coll[name])
    for k, v in c["scalars"].items():
        assert abs(v["rel"]) < TIGHT, (k, v)
    assert c["profiles"]["nu"]["max_abs"] < TIGHT * 0.2


def test_printed_54_is_detectably_wrong(paper):
    r = solve_paper(BUILTIN["fig10"], PaperOptions(printed=frozenset({"54"})), guess="dilute")
    ok = paper["fig10"]
    assert abs(r.flow_rate - ok.flow_rate) / ok.flow_rate > 10 * AGREE


def test_surface_closure_collapses_to_the_trivial_state(paper):
    """(62) with nu_n = 0: nu = 0 is its only root for w_(n-1) of order 1."""
    base = paper["fig10"]
    r = solve_paper(BUILTIN["fig10"], PaperOptions(closure="surface", theta_w=1.0, theta_v=1.0,
                                                   height=base.height, max_iter=20), guess=base)
    assert r.status == "collapsed" and not r.success
    assert r.history["holdup"][0] < 1e-9 * base.holdup


def test_options_are_checked():
    with pytest.raises(ValueError, match="closure"):
        PaperOptions(closure="top")
    with pytest.raises(ValueError, match="printed"):
        PaperOptions(printed=frozenset({"99"}))
    with pytest.raises(ValueError, match="51"):
        PaperOptions(printed=frozenset({"51"}))
    with pytest.raises(ValueError, match="theta_v"):
        PaperOptions(theta_v=0.0)
    assert set(PRINTABLE) == {"51", "54", "57", "59", "61"}


def test_overburden_closures_agree_for_a_profile_that_ends_in_zero():
    P = Problem.from_scene(BUILTIN["fig9"])
    M = Model(P)
    eta = cosine_grid(8.0, 40)
    nu = 0.3 * (1 - eta / 8.0) ** 2
    m = float(np.sum(0.5 * np.diff(eta) * (nu[:-1] + nu[1:])))
    Nh = _overburden(M, eta, nu, m * P.cos_a, "holdup", frozenset())
    Ns = _overburden(M, eta, nu, m * P.cos_a, "surface", frozenset())
    assert np.allclose(Nh, Ns, atol=1e-13)


def test_observed_order_is_two():
    """Error of the slip at n = 60, 120, 240 against a fine-grid Richardson reference (fixed H)."""
    scene = BUILTIN["fig10"]
    H = solve_paper(scene, PaperOptions(n=120), guess="dilute").height
    vals = {}
    for n in (60, 120, 240, 480):
        r = solve_paper(scene, PaperOptions(n=n, height=H, tol=1e-10), guess="dilute")
        assert r.status == "converged"
        vals[n] = (r.slip_velocity, r.flow_rate)
    for q in (0, 1):
        ref = vals[480][q] + (vals[480][q] - vals[240][q]) / 3.0          # Richardson, p = 2
        e = [abs(vals[n][q] - ref) for n in (60, 120, 240)]
        orders = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
        for p in orders:
            assert abs(p - EXPECTED_ORDER) < 0.3, orders


def test_crosscheck_writes_outputs(tmp_path):
    from bvp_chute.io.results import write_crosscheck
    out = crosscheck(BUILTIN["fig10"])
    paths = write_crosscheck(out, tmp_path, title="fig10")
    assert [p.name for p in paths] == ["crosscheck.json", "crosscheck.png"]
    assert out["agree"] and (tmp_path / "crosscheck.json").exists() and (tmp_path / "crosscheck.png").exists()
    assert out["paper_iterations"] > 0 and out["collocation_time_s"] > 0
    assert abs(out["comparison"]["scalars"]["slip_velocity"]["rel"]) < AGREE


def test_scene_by_height_is_refused():
    from dataclasses import replace
    sc = replace(BUILTIN["fig10"], holdup=None, height=14.0)
    with pytest.raises(ValueError, match="holdup"):
        solve_paper(sc)


def test_dense_state_is_an_unstable_fixed_point_the_stopping_rule_hides():
    """fig9's dense state (collocation) as start, Theta = 0.1: the paper's 1e-4 rule fires
    while the discrete residual is growing (validation/results/paper_scheme_report.md, C), under the printed reading."""
    fig9 = BUILTIN["fig9"].with_(model=ModelOptions(reading="printed_wall"))   # derived has no dense state here
    dense = solve(fig9, guess="dense")
    assert dense.success and dense.regime == "dense"
    r = solve_paper(fig9, PaperOptions(theta_w=0.1, theta_v=0.1, tol=1e-300, max_iter=150),
                    guess=dense)
    ch, res = r.history["change"], r.history["residual"]
    k = int(np.nonzero(ch < 1e-4)[0][0])                  # where the paper's rule would stop
    assert res[k] < 2e-4
    assert res[-1] > 10 * res[k]                           # ... but the iteration diverges
    assert r.slip_velocity > dense.slip_velocity
