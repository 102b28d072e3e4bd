"""The model's own transient (bvp_chute.studies.transient): physics of the time integration.

* The pieces: Clenshaw-Curtis weights exact for polynomials, the height H from int dm/nu, the reduced
  right-hand side's Jacobian (algebraic unknowns eliminated) against central differences and, at a
  steady state, against ``Columns.reduced``.
* Linear stability seen in time: from a steady state plus eps times its leading eigenmode the deviation
  grows (dense state of figure 10, unstable) or decays (dilute state, stable) at the rate of the
  eigenvalue; a generic perturbation of the stable state stays small and ends decaying at that rate.
* Balances the integrator does not enforce: d/dt int u dm = M sin(alpha) - S_w and the energy budget,
  recomputed from the saved fields with the steady path's coefficients.
* Failure is reported: a status that is not "completed", the reason and the time.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from bvp_chute.model import NU_M, scenes
from bvp_chute.solve.problem import Problem
from bvp_chute.solve.unsteady import Columns, initial_from_solution
from bvp_chute.studies import transient as TR


@pytest.fixture(scope="module")
def fig10():
    from bvp_chute.solve.census import census
    sc = scenes.builtin("fig10")
    states = census(sc).states
    assert [s.verdict for s in states] == ["flowing", "near_packed"]
    return sc, states


def _steady(sc, st, n):
    cols = Columns(Problem.from_scene(sc, st.holdup), n)
    s = cols.steady(initial_from_solution(cols, st.solution))
    assert s.converged, s.message
    return cols, s.y


# ---------------------------------------------------------------------------------------------
# pieces
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [8, 9, 24])
def test_clenshaw_curtis_integrates_polynomials_of_degree_n(n):
    M = 2.7
    m = M * (1 - np.cos(np.pi * np.arange(n + 1) / n)) / 2
    w = TR.clenshaw_curtis(n, M)
    for p in range(n + 1):
        assert w @ m ** p == pytest.approx(M ** (p + 1) / (p + 1), rel=1e-12)


def test_height_is_the_integral_of_dm_over_nu_above_the_level():
    """nu = a + b m (linear, resolved exactly): nu = 1e-2 at m* = (1e-2 - a)/b and
    H = int_m*^M dm/(a + b m) = ln(nu(M)/1e-2)/b, to the error of 8-point Gauss-Legendre on each node
    interval (1/nu is not a polynomial: 2.4e-11 here)."""
    n, M = 16, 3.0
    m = M * (1 - np.cos(np.pi * np.arange(n + 1) / n)) / 2
    a, b = -0.02, 0.15
    nu = a + b * m
    assert TR.height(m, nu) == pytest.approx(math.log((a + b * M) / 1e-2) / b, rel=1e-10)
    assert math.isnan(TR.height(m, np.full(n + 1, 1e-3)))


def test_reduced_jacobian_matches_finite_differences(fig10):
    sc, states = fig10
    cols, ys = _steady(sc, states[-1], 24)
    k = cols.n + 1
    y = ys.copy()
    y[k:2 * k - 1] = 1e-3 * np.sin(np.arange(k - 1))       # v != 0 and off the steady state
    y[3 * k:] *= 1.02
    red = TR.Reduced(cols)
    z = y[cols.differential]
    J = red.jac(0.0, z)
    d = np.random.default_rng(7).standard_normal(z.size) * np.maximum(np.abs(z), 1e-2)
    h = 1e-6
    fd = (red.rhs(0.0, z + h * d) - red.rhs(0.0, z - h * d)) / (2 * h)
    assert np.max(np.abs(fd - J @ d)) < 1e-6 * np.max(np.abs(J @ d))
    # the consistent state meets the wall's conditions and the explicit algebraic rows
    yc = red.full(z)
    F = cols.residual(yc)
    assert np.max(np.abs(F[cols.algebraic])) < 1e-12 * max(1.0, np.max(np.abs(yc)))
    # at the steady state the reduced Jacobian is the linearisation of Columns.reduced
    A, _ = cols.reduced(ys)
    assert np.allclose(red.jac(0.0, ys[cols.differential]), A, rtol=1e-10, atol=1e-10 * np.max(np.abs(A)))


# ---------------------------------------------------------------------------------------------
# linear stability in time
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("which, n, t_end, eps", [(-1, 128, 3000.0, 1e-5), (-1, 128, 3000.0, -1e-5),
                                                  (0, 64, 3000.0, 1e-4)],
                         ids=["dense+", "dense-", "dilute"])
def test_deviation_grows_or_decays_at_the_leading_eigenvalue(fig10, which, n, t_end, eps):
    """The fit of log(deviation) over the second half agrees with the eigenvalue of the same grid to
    1e-3 relative (measured: about 1e-5), the dense state departing (s > 0), the dilute one returning."""
    sc, states = fig10
    cols, ys = _steady(sc, states[which], n)
    s, q = TR.leading_mode(cols, ys)
    assert (s > 0) == (which == -1)
    tr = TR.integrate(sc, ys + eps * q, t_end, columns=cols, rtol=1e-10, t_save=200)
    assert tr.status == "completed", tr.message
    dev = tr.deviation(ys)
    assert dev[0] == pytest.approx(abs(eps), rel=1e-6)
    fit = TR.fit_rate(tr.t, dev, t_end / 2, t_end)
    assert fit["straightness"] < 1e-3                       # a straight line in log: one mode
    assert fit["rate"] == pytest.approx(s, rel=1e-3)
    assert dev[-1] == pytest.approx(abs(eps) * math.exp(s * t_end), rel=1e-2)


def test_stable_state_stays_and_ends_decaying_at_its_eigenvalue(fig10):
    """A smooth generic perturbation (1e-3 of each field's scale) of the dilute state: the deviation
    never exceeds 10 times its start (it grows transiently, by 2.5 here: the linearisation is not
    normal) and after 20000 (d/g)^(1/2) it is below 1e-3 of it, decaying at the leading eigenvalue."""
    sc, states = fig10
    cols, ys = _steady(sc, states[0], 64)
    s, _ = TR.leading_mode(cols, ys)
    k = cols.n + 1
    scale = TR.field_scale(cols, ys)
    x = 2 * cols.m / cols.M - 1
    rng = np.random.default_rng(5)
    pert = np.concatenate([np.polynomial.legendre.legval(x, rng.standard_normal(4)) * scale[b * k]
                           for b in range(4)])
    d = cols.differential
    y0 = ys + 1e-3 * pert / np.max(np.abs(pert[d]) / scale[d])
    tr = TR.integrate(sc, y0, 20000.0, columns=cols, rtol=1e-9, t_save=400)
    assert tr.status == "completed", tr.message
    dev = tr.deviation(ys)
    assert dev[0] == pytest.approx(1e-3, rel=1e-6)
    assert np.max(dev) < 1e-2
    assert dev[-1] < 1e-6
    assert TR.fit_rate(tr.t, dev, 10000.0, 20000.0)["rate"] == pytest.approx(s, rel=1e-2)
    assert np.max(np.abs(tr.slip_velocity[-1] - states[0].slip_velocity)) < 1e-5 * states[0].slip_velocity


# ---------------------------------------------------------------------------------------------
# balances the integrator does not enforce
# ---------------------------------------------------------------------------------------------
def test_momentum_and_energy_budgets_of_a_start_from_rest():
    """Figure 9's scene from rest (uniform nu 0.29, w 0.2): the collapse onto the wall and the start of
    the flow, 20 (d/g)^(1/2).  int u dm - its start equals the time integral of M sin(alpha) - S_w to
    1e-5 of its change, and d/dt int u dm (central differences of the saved values) equals M sin(alpha)
    - S_w to 1e-3 of M sin(alpha) at every interior saved time; the kinetic-energy budget closes to
    1e-4.  S_w, K_w and the dissipation are recomputed with ``Problem.coefficients_nu``."""
    sc = scenes.builtin("fig9")
    cols = Columns(Problem.from_scene(sc), 64)
    y0 = TR.rest_start(cols, 0.29, 0.2, 0.05)
    tr = TR.integrate(sc, y0, 20.0, columns=cols, rtol=1e-7, t_save=800)
    assert tr.status == "completed", tr.message
    mb = tr.momentum_budget()
    assert mb["defect"] < 1e-5
    p, t = mb["momentum"], mb["t"]
    rate = (p[2:] - p[:-2]) / (t[2:] - t[:-2])
    sin_a = cols.P.tan_a * cols.P.cos_a
    assert np.max(np.abs(rate - mb["supply"][1:-1])) < 1e-3 * cols.M * sin_a
    assert p[-1] > 0.5 * cols.M * sin_a              # the bed moves: the check is not of a state at rest
    # the wall shear is the generated unsteady S at the wall (two independent evaluations)
    T, _ = cols._terms(tr.y[-1])
    assert mb["wall_shear"][-1] == pytest.approx(T[1][-1], rel=1e-10)
    eb = tr.energy_budget()
    assert eb["defect"] < 1e-4
    assert np.max(np.abs(eb["energy"] - eb["energy"][0])) > 1.0


def test_mean_velocity_and_height_of_a_steady_state_are_the_census_numbers(fig10):
    sc, states = fig10
    st = states[0]
    cols, ys = _steady(sc, st, 64)
    tr = TR.integrate(sc, ys, 100.0, columns=cols, t_save=4)
    assert tr.status == "completed", tr.message
    assert tr.mean_velocity[-1] == pytest.approx(st.flow_rate / st.holdup, rel=1e-6)
    assert tr.height[-1] == pytest.approx(st.height[1e-2], rel=1e-4)
    assert tr.slip_velocity[-1] == pytest.approx(st.slip_velocity, rel=1e-8)
    assert tr.surface_velocity[-1] == pytest.approx(st.surface_velocity, rel=1e-6)
    assert np.max(tr.deviation(ys)) < 1e-9


# ---------------------------------------------------------------------------------------------
# failure is reported
# ---------------------------------------------------------------------------------------------
def test_leaving_the_domain_is_reported_with_the_field_and_time():
    """A dilute bed thrown upward (v = 3 (1 - m/M)) expands and cools until w reaches 0."""
    sc = scenes.builtin("fig9")
    cols = Columns(Problem.from_scene(sc), 24)
    k = cols.n + 1
    y0 = TR.rest_start(cols, 0.1, 0.2, 0.1)
    y0[k:2 * k] = 3.0 * (1 - cols.m / cols.M)
    tr = TR.integrate(sc, y0, 10.0, columns=cols, rtol=1e-3)
    assert tr.status == "left_domain"
    assert not tr.ok
    assert "w = -" in tr.message and "at t = " in tr.message
    assert tr.t[-1] < 10.0
    assert np.min(tr.fields(tr.t.size - 1)["w"]) <= 0          # the offending state is kept to look at


def test_step_size_collapse_is_reported_as_failed():
    """A bed near packing with almost no fluctuation energy: the balances are singular (w -> 0)."""
    sc = scenes.builtin("fig9")
    cols = Columns(Problem.from_scene(sc), 24)
    y0 = TR.rest_start(cols, 0.6, 1e-3, 0.1)
    tr = TR.integrate(sc, y0, 10.0, columns=cols, rtol=1e-6)
    assert tr.status == "failed"
    assert "Required step size" in tr.message and "after t = " in tr.message
    assert tr.t[-1] < 1.0


def test_stop_and_budget_statuses():
    sc = scenes.builtin("fig9")
    cols = Columns(Problem.from_scene(sc), 16)
    y0 = TR.rest_start(cols, 0.29, 0.2, 0.1)
    tr = TR.integrate(sc, y0, 50.0, columns=cols, stop=lambda t, y: "asked" if t > 1.0 else None)
    assert tr.status == "stopped" and tr.ok and "asked" in tr.message and 1.0 < tr.t[-1] < 50.0
    tr = TR.integrate(sc, y0, 50.0, columns=cols, wall_clock=0.0)
    assert tr.status == "budget" and not tr.ok and tr.t.size == 2


def test_invalid_input_is_refused_before_any_work():
    sc = scenes.builtin("fig9")
    cols = Columns(Problem.from_scene(sc), 16)
    y0 = TR.rest_start(cols, 0.29, 0.2, 0.1)
    k = cols.n + 1
    with pytest.raises(ValueError, match="t_end = -1"):
        TR.integrate(sc, y0, -1.0, columns=cols)
    bad = y0.copy()
    bad[5] = NU_M
    with pytest.raises(ValueError, match="nu = 0.644 at node 5"):
        TR.integrate(sc, bad, 1.0, columns=cols)
    bad = y0.copy()
    bad[3 * k + 2] = 0.0
    with pytest.raises(ValueError, match="w = 0 at node 2"):
        TR.integrate(sc, bad, 1.0, columns=cols)
    with pytest.raises(ValueError, match="n = 16, not n = 24"):
        TR.integrate(sc, y0, 1.0, n=24)
    with pytest.raises(ValueError, match="method = 'RK45'"):
        TR.integrate(sc, y0, 1.0, columns=cols, method="RK45")
    with pytest.raises(ValueError, match="t_save"):
        TR.integrate(sc, y0, 1.0, columns=cols, t_save=[0.5, 0.2])
    with pytest.raises(ValueError, match="w0 = 0"):
        TR.rest_start(cols, 0.29, 0.0, 0.1)


# ---------------------------------------------------------------------------------------------
# where the transients go (validation/dem/transient.py runs them at more grids and starts)
# ---------------------------------------------------------------------------------------------
@pytest.mark.slow
def test_from_rest_figure_9_lands_on_its_census_state():
    """The DEM's start (u = 0, uniform nu = 0.289, w = 0.212) on figure 9's scene: the column collapses,
    then accelerates and dilates onto the one steady state the census finds (slip, mean velocity and
    H(1e-2) to 1e-4 by t = 8000)."""
    from bvp_chute.solve.census import census
    sc = scenes.builtin("fig9")
    (st,) = census(sc).states
    cols = Columns(Problem.from_scene(sc), 64)
    saves = np.concatenate([np.linspace(0.0, 100.0, 401), np.linspace(200.0, 8000.0, 79)])
    tr = TR.integrate(sc, TR.rest_start(cols, 0.289, 0.212, 0.05), 8000.0, columns=cols, rtol=1e-6, t_save=saves)
    assert tr.status == "completed", tr.message
    assert np.min(tr.height) < 0.6 * tr.height[0]          # it collapsed first
    assert tr.slip_velocity[-1] == pytest.approx(st.slip_velocity, rel=1e-4)
    assert tr.mean_velocity[-1] == pytest.approx(st.flow_rate / st.holdup, rel=1e-4)
    assert tr.height[-1] == pytest.approx(st.height[1e-2], rel=1e-4)


@pytest.mark.slow
def test_from_rest_figure_10_comes_to_rest(fig10):
    """The same start on figure 10's scene: the column packs against the wall (max nu -> nu_m, H -> M/nu_m)
    and stops, its mean velocity falling at a constant rate: the census's states (a dilute flow and the
    unstable dense one) are not reached; the stop test names the approach to rest."""
    sc, states = fig10
    cols = Columns(Problem.from_scene(sc, states[0].holdup), 64)
    tr = TR.integrate(sc, TR.rest_start(cols, 0.292, 0.212, 0.05), 1000.0, columns=cols, rtol=1e-6,
                      stop=TR.ComingToRest(cols, fraction=0.2), t_save=2000)
    assert tr.status == "stopped" and "coming to rest" in tr.message, tr.message
    assert 100.0 < tr.t[-1] < 400.0
    assert np.max(tr.fields(tr.t.size - 1)["nu"]) > NU_M * (1 - 1e-4)
    assert tr.height[-1] == pytest.approx(cols.M / NU_M, rel=2e-3)
    late = tr.t > 50.0
    dU = np.diff(tr.mean_velocity[late]) / np.diff(tr.t[late])
    assert np.all(dU < 0)                                   # decelerating all the way after the collapse
    assert np.max(tr.mean_velocity) < 0.5 * states[1].flow_rate / states[1].holdup
