"""Linear stability of the §5 iteration at the census states (bvp_chute.studies.scheme_stability).

What is checked, and why the bounds are what they are:

* the Jacobian assembled from the blocks (finite differences of the w solve (ii) at the relative
  step 1e-5, (62) analytic, the sequential relaxed sweep (63)-(65)) against central directional
  derivatives of the scheme's own sweep at the step 1e-5, in a random and in the leading direction:
  measured agreement 1e-8..8e-6 (nu scaled by its largest value; the tail's nu ~ 1e-9 is fixed by
  (62) only to ~1e-7 of itself, the round-off of N0 - trapezoid), bound 1e-4.  The simultaneous
  update (1 - Theta) I + Theta dPhi_1/dx is shown to fail the same check;
* the colored differences of (ii) against the column-by-column ones at another step (1e-4):
  measured 2.5e-7 (in relative perturbations), bound 1e-5;
* the fixed point of the map against the census state: the scheme's error, O(n^-2), shrinks by
  4.0 when n doubles (measured 4.03 on figure 9's state; bounds 3.6-4.4);
* the spectral radius against the residual of the scheme iterated from the state: where lambda_1
  is real, the residual's factor per iteration matches rho to 1e-3 from a start in the linear
  regime (the fixed point kicked along the leading eigenvector; measured 1e-7..1e-5 on figure 9's
  and 10's states), and to 3 % from the census state itself (measured 0.01-0.7 %: the transient
  of the other modes and the nonlinear drift of a start O(n^-2) away).
"""
import math
import warnings

import numpy as np
import pytest

from bvp_chute import ModelOptions
from bvp_chute.model import NU_M
from bvp_chute.model.scenes import BUILTIN
from bvp_chute.solve.census import census
from bvp_chute.solve.problem import Problem
from bvp_chute.studies import paper_scheme as ps
from bvp_chute.studies import scheme_stability as ss

#: a coarse Theta scan (each point an eigenproblem of order 2n + 1 = 301)
FAST = ss.SchemeStabilityOptions(theta_points=10, theta_grid=(0.5, 1.0), theta_tol=1e-3)


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


@pytest.fixture(scope="module")
def fig10():
    """Figure 10's two census states (dilute flowing, near_packed) and their stability."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sc = BUILTIN["fig10"]
        states = census(sc).states
        assert [s.verdict for s in states] == ["flowing", "near_packed"]
        return {s.verdict: ss.scheme_stability(sc, s, FAST) for s in states}


def _model(r):
    return ps.Model(Problem.from_scene(r.scene))


def test_the_sweep_does_not_read_u(fig10):
    """u enters none of (ii)-(iv): the basis for leaving it out of the Jacobian (its eigenvalues are 0)."""
    r = fig10["flowing"]
    M, N0 = _model(r), Problem.from_scene(r.scene).N0
    opt = ps.PaperOptions(theta_w=0.6, theta_v=0.8)
    a, _ = ps.sweep(M, r.eta, (r.nu, r.w, r.u, r.slip_velocity), N0, opt)
    b, _ = ps.sweep(M, r.eta, (r.nu, r.w, 1e3 * np.cos(r.eta), r.slip_velocity), N0, opt)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


@pytest.mark.parametrize("kind", ["flowing", "near_packed"])
def test_relaxed_jacobian_is_the_derivative_of_the_scheme_sweep(fig10, kind):
    r = fig10[kind]
    M, N0, n = _model(r), Problem.from_scene(r.scene).N0, r.n
    x = ss._pack(r.w, r.nu, r.slip_velocity)
    D = np.concatenate([np.full(n, r.w.max()), r.nu * (1 - r.nu / NU_M), [abs(r.slip_velocity)]])
    scale = np.concatenate([np.full(n, r.w.max()), np.full(n, r.nu.max()), [abs(r.slip_velocity)]])
    J = ss.map_jacobian(M, r.eta, r.nu, r.w, r.slip_velocity)
    rng = np.random.default_rng(7)
    h = 1e-5
    for tw, tv in ((1.0, 1.0), (0.4, 0.9)):
        A = ss.relaxed_jacobian(J, tw, tv)
        _, v1 = ss.leading(A, vectors=True)
        popt = ps.PaperOptions(theta_w=tw, theta_v=tv, newton_tol=r.map_nu_tol)
        for i, v in enumerate((D * rng.standard_normal(2 * n + 1), np.real(v1))):
            fd = (ss._map(M, r.eta, x + h * v, N0, popt) - ss._map(M, r.eta, x - h * v, N0, popt)) / (2 * h)
            err = np.max(np.abs(fd - A @ v) / scale) / np.max(np.abs(A @ v) / scale)
            assert err < 1e-4, (tw, tv, err)
            if tw < 1 and i == 0:
                # the simultaneous update is not the sweep's derivative: (iii) uses the new w, (iv) the new nu
                naive = (1 - tw) * np.eye(2 * n + 1) + tw * ss.relaxed_jacobian(J)
                bad = np.max(np.abs(fd - naive @ v) / scale) / np.max(np.abs(A @ v) / scale)
                assert bad > 100 * err


def test_colored_differences_agree_with_column_differences_at_another_step(fig10):
    for r in fig10.values():
        M = _model(r)
        a = ss.relaxed_jacobian(ss.map_jacobian(M, r.eta, r.nu, r.w, r.slip_velocity, step=1e-5))
        b = ss.relaxed_jacobian(ss.map_jacobian(M, r.eta, r.nu, r.w, r.slip_velocity, step=1e-4, method="columns"))
        assert ss._step_difference(a, b, r.w, r.nu, r.slip_velocity) < 1e-5
        assert r.jacobian_step_difference < 1e-5 and r.eigenvalue_step_difference < 1e-5


def test_fixed_point_is_the_census_state_to_the_scheme_order():
    sc = BUILTIN["fig9"]
    st = census(sc).states[0]
    # Newton asked for 1e-12 on x - Phi(x): what the 1e-12 claim on the scheme's own residual needs (at the
    # default 1e-10 it may stop after two steps with that residual near 3e-11)
    r = {n: ss.fixed_point(sc, st, ss.SchemeStabilityOptions(n=n, newton_tol=1e-12)) for n in (150, 300)}
    for x in r.values():
        assert x.status == "converged" and x.converged
        assert x.residual < x.options.newton_tol and x.scheme_residual < 1e-12
    assert r[150].height == r[300].height                     # the same domain: the ratio is the order alone
    assert r[150].distance_to_census_state < 1e-3
    for key in ("distance_to_census_state", "slip_difference"):
        q = getattr(r[150], key) / getattr(r[300], key)
        assert 3.6 < q < 4.4, (key, q)


def test_dilute_state_oscillates_unrelaxed_and_is_reached_with_relaxation(fig10):
    """Figure 10's dilute state: lambda_1 real and < -1 (the unrelaxed scheme overshoots and leaves,
    alternating), rho < 1 for small Theta; the scheme started there at Theta = 0.7 stays."""
    r = fig10["flowing"]
    lam = r.leading_eigenvalue
    assert abs(lam.imag) < 1e-9 * abs(lam) and lam.real < -1 and r.spectral_radius > 1
    assert r.reachable and r.small_theta_rate < 0
    assert len(r.theta_range) == 1 and r.theta_range[0][0] == 0.0 and r.theta_range[0][1] < 1.0
    stay = ss.cross_check(r, 0.7, iterations=80)
    assert stay.predicted < 1 and stay.status != "runaway" and stay.distance_to_fixed_point < 1e-8
    leave = ss.cross_check(r, 1.0, start="kicked", iterations=80)
    assert leave.measured > 1 and abs(leave.relative_error) < 1e-3 and leave.distance_to_fixed_point > 1e-3


def test_dilute_state_with_rho_below_one_is_where_the_unrelaxed_scheme_stays():
    sc = BUILTIN["fig9"].with_(model=ModelOptions(reading="printed_wall"))
    st = census(sc).states[0]
    assert st.verdict == "flowing" and st.max_nu < 0.2
    r = ss.scheme_stability(sc, st, FAST)
    assert r.spectral_radius < 1 and r.reachable and r.theta_range == ((0.0, 1.0),)
    c = ss.cross_check(r, 1.0, iterations=60)
    assert c.status != "runaway" and c.distance_to_fixed_point < 1e-8
    k = ss.cross_check(r, 1.0, start="kicked", iterations=60)
    assert abs(k.relative_error) < 1e-3, k


def test_dense_state_is_unreachable_and_the_scheme_leaves_at_rate_rho(fig10):
    r = fig10["near_packed"]
    lam = r.leading_eigenvalue
    assert r.spectral_radius > 1 and abs(lam.imag) < 1e-9 and lam.real > 1
    J = ss.relaxed_jacobian(ss.map_jacobian(_model(r), r.eta, r.nu, r.w, r.slip_velocity))
    v = r.leading_vector
    assert np.max(np.abs(J @ v - lam * v)) < 1e-8 * np.max(np.abs(lam * v))
    assert r.small_theta_rate > 0 and r.theta_range == () and not r.reachable
    assert all(p[2] > 1 for p in r.theta_pairs) and np.all(r.rho_theta > 1)
    c = ss.cross_check(r, 1.0, iterations=150)                 # the scheme started on the census state
    assert abs(c.relative_error) < 0.03, c
    k = ss.cross_check(r, 0.3, start="kicked", iterations=250)
    assert abs(k.relative_error) < 1e-3, k
    naive = 1 - 0.3 + 0.3 * lam.real
    assert abs(k.measured - naive) > 5 * abs(k.measured - k.predicted)


def test_newton_that_does_not_converge_reports_a_status_not_numbers():
    """n = 75 cannot hold figure 10's dense surface layer: the census profile is not in Newton's basin."""
    sc = BUILTIN["fig10"]
    st = census(sc).states[1]
    r = ss.scheme_stability(sc, st, ss.SchemeStabilityOptions(n=75, theta_points=2, theta_grid=(1.0,)))
    assert r.status in ("not_converged", "failed") and not r.converged_fixed_point and r.reason
    assert math.isnan(r.spectral_radius) and r.reachable is None and r.theta_range == ()
    with pytest.raises(ValueError, match="result"):
        ss.cross_check(r)


def test_inputs_are_checked_before_any_work(fig10):
    with pytest.raises(ValueError, match="n = 3"):
        ss.SchemeStabilityOptions(n=3)
    with pytest.raises(ValueError, match="fd_step"):
        ss.SchemeStabilityOptions(fd_step=0.0)
    with pytest.raises(ValueError, match="theta_grid"):
        ss.SchemeStabilityOptions(theta_grid=(0.5, 1.5))
    with pytest.raises(ValueError, match="printed"):
        ss.SchemeStabilityOptions(printed=frozenset({"51"}))
    st = census(BUILTIN["fig10"]).states[0]
    from dataclasses import replace
    with pytest.raises(ValueError, match="state.solution"):
        ss.scheme_stability(BUILTIN["fig10"], replace(st, solution=None))
    with pytest.raises(ValueError, match="options"):
        ss.scheme_stability(BUILTIN["fig10"], st, ps.PaperOptions())
    with pytest.raises(ValueError, match="start"):
        ss.cross_check(fig10["flowing"], start="wall")
    with pytest.raises(ValueError, match="theta_w"):
        ss.cross_check(fig10["flowing"], 0.0)
    with pytest.raises(ValueError, match="theta_v"):
        ss.relaxed_jacobian(ss.map_jacobian(_model(fig10["flowing"]), fig10["flowing"].eta, fig10["flowing"].nu,
                                            fig10["flowing"].w, fig10["flowing"].slip_velocity), 1.0, 1.2)
