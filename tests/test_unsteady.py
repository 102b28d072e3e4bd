"""The unsteady balances (symbolic/unsteady.py) and their collocation in the mass coordinate.

* SymPy: the balances at rest in v are the steady system (27)-(30) (the derivation's own check);
  the generated terms and wall conditions equal their SymPy expressions (40-digit mpmath), and their
  derivatives equal central differences.
* The collocation: its analytic Jacobian equals central differences of its residual; Newton on the
  Chebyshev grid from a census profile converges to the census's steady state (slip and surface
  velocity to 1e-9), i.e. the steady states of the unsteady balances are the steady system's, for
  each reading's form switches.
"""
from __future__ import annotations

import importlib

import mpmath
import numpy as np
import pytest
import sympy as sp

from bvp_chute._generated import unsteady as gen_u
from test_generated import MP_DPS, _lam, _mp, random_k, random_params

NU_M = 0.644


def test_balances_at_rest_are_the_steady_system():
    from symbolic import unsteady as U
    assert U.steady_check() == {"Pi = N (30)": 0, "(27)": 0, "(28)": 0, "(29)": 0}


def test_normal_stress_has_the_bulk_term_and_material_rates_lose_the_convection():
    """Pi - N is (4/3) F1 w nu v_m (7 with beta for the printed rho: traceless deviator); the rates at
    fixed m carry no v (the mass coordinate absorbs the convection)."""
    from symbolic import constitutive as C
    from symbolic import unsteady as U
    B = U.balances()
    red = C.reduce_laws()
    extra = sp.simplify(B.Pi - red.N_hat.subs(C.W, U.w))
    assert sp.simplify(extra - sp.Rational(4, 3) * red.F1 * U.w * C.nu * U.v_m) == 0
    assert all(U.v not in e.free_symbols for e in B.rates.values())


def _closure(rd="ma_ahmadi"):
    return importlib.import_module(f"bvp_chute._generated.chi_{rd}")


@pytest.mark.parametrize("forms", [(0.0, 0.0, 0.0, 1.0, 0.0), (1.0, 1.0, 1.0, -1.0, 1.0)], ids=["derived", "printed"])
def test_terms_match_sympy(forms, rng):
    from symbolic import closures as Cl
    from symbolic import system as S
    from symbolic import unsteady as U
    exprs, J = U.factored_terms()
    exprs = [e.subs(U.sin_a, U.tan_a * U.cos_a) for e in exprs]
    J = J.subs(U.sin_a, U.tan_a * U.cos_a)
    defs = S.build_factored().definitions
    chi_e, chi1_e, chi2_e = Cl.chi_derivatives("ma_ahmadi")
    full = {S.COEFFICIENT_SYMBOLS[n]: defs[n] for n in S.COEFFICIENT_NAMES if n != "chi"}
    flat = [e.subs(full) for e in exprs] + [J[i, j].subs(full) for i in range(7) for j in range(6)]
    flat = [e.subs({S.chi2: chi2_e, S.chi1: chi1_e}).subs(S.COEFFICIENT_SYMBOLS["chi"], chi_e) for e in flat]
    args = (U.nu, U.w, U.nu_m, U.v_m, U.u_m, U.w_m) + S.PARAMS
    f = _lam(args + (S.z,), flat)
    cl = _closure()
    for _ in range(5):
        p = random_params(rng, cg_flux=True, forms=forms)
        nu = rng.uniform(1e-3, 0.62)
        vals = (nu, rng.uniform(0.1, 3.0), *rng.uniform(-2.0, 2.0, 4))
        T, Jg = gen_u.terms(*vals, p, cl)
        got = list(T) + list(Jg.ravel())
        with mpmath.workdps(MP_DPS):
            want = [float(v) for v in f(*(_mp(v) for v in (*vals, *p)), _mp(1 - nu / NU_M))]
        scale = max(1.0, max(abs(v) for v in want))
        assert np.allclose(got, want, rtol=1e-11, atol=1e-11 * scale)


@pytest.mark.parametrize("wall", gen_u.WALLS)
def test_term_and_wall_derivatives_match_finite_differences(wall, rng):
    cl = _closure()
    fw = getattr(gen_u, f"wall_{wall}")
    h = 1e-6
    for _ in range(4):
        p = random_params(rng, cg_flux=True)
        k = random_k(rng, wall)
        x = np.array([rng.uniform(0.01, 0.6), rng.uniform(0.2, 3.0), *rng.uniform(-1.0, 1.0, 4)])
        T, J = gen_u.terms(*x, p, cl)
        for j in range(6):
            e = np.zeros(6)
            e[j] = h * max(1.0, abs(x[j]))
            fd = (gen_u.terms(*(x + e), p, cl)[0] - gen_u.terms(*(x - e), p, cl)[0]) / (2 * e[j])
            assert np.allclose(J[:, j], fd, rtol=1e-6, atol=1e-7 * max(1.0, np.max(np.abs(T)))), (j, J[:, j], fd)
        xw = np.array([rng.uniform(0.0, 4.0), rng.uniform(0.05, 0.6), rng.uniform(0.3, 3.0), rng.uniform(0.1, 2.0),
                       rng.uniform(1.0, 5.0), rng.uniform(-1.0, 1.0)])
        r, Jw = fw(*xw, p, k, cl)
        for j in range(6):
            e = np.zeros(6)
            e[j] = h * max(1.0, abs(xw[j]))
            fd = (np.asarray(fw(*(xw + e), p, k, cl)[0]) - np.asarray(fw(*(xw - e), p, k, cl)[0])) / (2 * e[j])
            assert np.allclose(Jw[:, j], fd, rtol=1e-6, atol=1e-8 * max(1.0, np.max(np.abs(r)))), (wall, j)


def test_wall_conditions_match_the_steady_ones_at_rest(rng):
    """With S/Pi = tan(alpha) the unsteady wall conditions are the steady slip and energy flux (the
    generated wall module's), so the steady states coincide."""
    from bvp_chute._generated import wall_bumpy as wb
    cl = _closure()
    for _ in range(4):
        p = random_params(rng)
        k = random_k(rng)
        nu, w = rng.uniform(0.05, 0.6), rng.uniform(0.3, 3.0)
        Pi = rng.uniform(1.0, 5.0)
        S = p[0] * Pi
        slip = float(wb.slip(nu, 1 - nu / NU_M, w, p, k, cl)[0])
        q = float(wb.energy_flux(slip, w, nu, 1 - nu / NU_M, p, k, cl)[0])
        r, _ = gen_u.wall_bumpy(slip, nu, w, S, Pi, q * Pi, p, k, cl)
        assert np.allclose(r, 0.0, atol=1e-12 * max(1.0, abs(slip), abs(q * Pi)))


# ---------------------------------------------------------------------------------------------
# the collocation
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fig10_states():
    from bvp_chute.model import scenes
    from bvp_chute.solve.census import census
    sc = scenes.builtin("fig10")
    return sc, census(sc).states


def test_collocation_jacobian_matches_finite_differences(fig10_states):
    from bvp_chute.solve.problem import Problem
    from bvp_chute.solve.unsteady import Columns, initial_from_solution
    sc, states = fig10_states
    st = states[-1]
    cols = Columns(Problem.from_scene(sc, st.holdup), 24)
    y = initial_from_solution(cols, st.solution)
    y[cols.n + 1:2 * (cols.n + 1)] = 1e-3 * np.sin(np.arange(cols.n + 1))     # v != 0: every term active
    F, J = cols.residual(y, jacobian=True)
    rng = np.random.default_rng(3)
    d = rng.standard_normal(y.size) * np.maximum(np.abs(y), 1e-2)
    d[0] = 0.0                                    # nu = 0 at the surface: no two-sided difference there
    h = 1e-6
    fd = (cols.residual(y + h * d) - cols.residual(y - h * d)) / (2 * h)
    assert np.max(np.abs(fd - J @ d)) < 1e-6 * np.max(np.abs(J @ d))


@pytest.mark.parametrize("which", [0, -1], ids=["dilute", "dense"])
def test_steady_state_on_the_grid_is_the_census_state(fig10_states, which):
    from bvp_chute.solve.problem import Problem
    from bvp_chute.solve.unsteady import Columns, initial_from_solution
    sc, states = fig10_states
    st = states[which]
    # the dense state is near packing (steep chi): the grid converges to it more slowly (n = 192 gives the
    # surface velocity to 9e-8, 256 to 4e-9, 384 to 2e-10)
    cols = Columns(Problem.from_scene(sc, st.holdup), 96 if which == 0 else 256)
    s = cols.steady(initial_from_solution(cols, st.solution))
    assert s.converged, s.message
    num = s.numbers()
    assert num["slip_velocity"] == pytest.approx(st.slip_velocity, rel=1e-8)
    assert num["surface_velocity"] == pytest.approx(st.surface_velocity, rel=1e-8)
    f = s.fields()
    assert np.max(np.abs(f["v"])) < 1e-10                 # at rest in the normal direction
    # the normal stress balance: G(nu) w^2 = m cos(alpha) at every node (Pi = N, (27) integrated)
    c = cols.P.coefficients_nu(f["nu"])
    assert np.allclose(c["G"] * f["w"] ** 2, f["m"] * cols.P.cos_a, rtol=1e-9, atol=1e-12)


def test_slip_free_wall_is_refused_with_the_reason():
    from bvp_chute.model import scenes
    from bvp_chute.solve.problem import Problem
    from bvp_chute.solve.unsteady import Columns
    sc = scenes.builtin("fig10").with_wall("jenkins_flat", mu_w=0.3)
    with pytest.raises(ValueError, match="leaves the slip free"):
        Columns(Problem.from_scene(sc, 5.0), 32)
    with pytest.raises(ValueError, match="n = 4"):
        Columns(Problem.from_scene(scenes.builtin("fig10"), 5.0), 4)
