"""The generated numerics: regeneration, agreement with SymPy, analytic Jacobians.

* Regeneration is byte-for-byte reproducible, and an edit of a symbolic input shows up.
* Every generated function equals the SymPy expression it was printed from, evaluated
  independently (``lambdify`` to mpmath at 40 digits, no CSE), to relative 1e-12
  times the value's cancellation condition number (1 where nothing cancels; see §2).
* Every analytic Jacobian equals central finite differences of the generated function.
"""
from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from bvp_chute import _generated as gen
from bvp_chute._generated import wall as gen_wall

ROOT = Path(__file__).resolve().parents[1]
GEN_DIR = ROOT / "bvp_chute" / "_generated"

VARIANT_NAMES = tuple(gen.VARIANTS)
FORMS = ("overburden", "height")
NU_M = 0.644
MP_DPS = 40
RTOL_SYMPY = 1e-12
RTOL_FD = 1e-6
FD_STEP = 1e-6


def _module(name):
    return importlib.import_module(f"bvp_chute._generated.{name}")


# ---------------------------------------------------------------------------
# 1. Regeneration
# ---------------------------------------------------------------------------
def _file_names(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir() if p.is_file()}


def test_regeneration_is_byte_identical(tmp_path):
    from symbolic import codegen

    out = tmp_path / "generated"
    written = codegen.generate(out)
    assert {p.name for p in written} == _file_names(out)
    assert _file_names(out) == _file_names(GEN_DIR), "generated file set differs from bvp_chute/_generated"
    differing = sorted(n for n in _file_names(GEN_DIR)
                       if (GEN_DIR / n).read_bytes() != (out / n).read_bytes())
    assert not differing, (f"regenerated files differ from the committed ones: {differing}; "
                           "run `python -m symbolic generate`")


def _without_hash(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if not ln.startswith("# INPUT_HASH:")]


def _hash_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.startswith("# INPUT_HASH:")]
    assert len(lines) == 1, "expected exactly one INPUT_HASH line"
    return lines[0]


_MUTATION_SCRIPT = """
import pathlib, sys
import symbolic, symbolic.codegen as cg
here = pathlib.Path.cwd().resolve()
assert pathlib.Path(symbolic.__file__).resolve().parent == here / "symbolic", symbolic.__file__
out = pathlib.Path(sys.argv[1])
out.mkdir(parents=True)
(out / "ma_ahmadi.py").write_text(cg.variant_module("ma_ahmadi", False))
(out / "wall.py").write_text(cg.wall_module())
"""


def test_edited_input_changes_regeneration(tmp_path):
    """Change beta_0 = 0.0853 rho_0 d of (9) in a copy of symbolic/ and regenerate from it."""
    copy = tmp_path / "copy"
    shutil.copytree(ROOT / "symbolic", copy / "symbolic", ignore=shutil.ignore_patterns("__pycache__"))
    cons = copy / "symbolic" / "constitutive.py"
    text = cons.read_text()
    old = "BETA0_COEF = sp.Rational(853, 10000)"
    assert text.count(old) == 1, "beta_0 definition not found where expected"
    cons.write_text(text.replace(old, "BETA0_COEF = sp.Rational(854, 10000)"))

    out = tmp_path / "out"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(copy)
    proc = subprocess.run([sys.executable, "-c", _MUTATION_SCRIPT, str(out)], cwd=copy, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr

    new = (out / "ma_ahmadi.py").read_text()
    committed = (GEN_DIR / "ma_ahmadi.py").read_text()
    assert new != committed
    assert _hash_line(new) != _hash_line(committed)
    # the code itself changed, not only the hash
    assert _without_hash(new) != _without_hash(committed)
    # wall.py does not use beta_0: same code, but its hash covers constitutive.py too
    new_wall = (out / "wall.py").read_text()
    committed_wall = (GEN_DIR / "wall.py").read_text()
    assert _hash_line(new_wall) != _hash_line(committed_wall)
    assert _without_hash(new_wall) == _without_hash(committed_wall)


# ---------------------------------------------------------------------------
# SymPy references (lambdify to mpmath, no CSE) and the condition of each output
# ---------------------------------------------------------------------------
def _lam(args, exprs):
    exprs = [sp.sympify(e) for e in exprs]
    free = set().union(*(e.free_symbols for e in exprs))
    extra = free - set(args)
    assert not extra, f"unexpected free symbols {extra}"
    return sp.lambdify(args, exprs, modules="mpmath", cse=False)


def _mp(v):
    return mpmath.mpf(float(v))


def _flat(M):
    return [M[i, j] for i in range(M.rows) for j in range(M.cols)]


_ONE = mpmath.mpf(1)


def _condition(e, env, memo):
    """(value, kappa) of expression ``e``: kappa is its cancellation condition number.

    kappa = 1 for an expression in which nothing cancels; an Add whose terms cancel
    has kappa = sum |term_i| kappa_i / |sum|, and kappa propagates through products,
    powers, exp and log by first-order error analysis.  Floating-point evaluation of
    ``e`` is accurate to about kappa times the unit roundoff, and no better, whatever
    the code that evaluates it.  ``env`` maps symbols to (value, kappa).
    """
    hit = memo.get(e)
    if hit is not None:
        return hit
    if e.is_Symbol:
        res = env[e]
    elif e.is_Rational:
        res = (mpmath.mpf(e.p) / e.q, _ONE)
    elif e.is_Add:
        ch = [_condition(a, env, memo) for a in e.args]
        v = mpmath.fsum(c[0] for c in ch)
        mag = mpmath.fsum(abs(c[0]) * c[1] for c in ch)
        res = (v, max(_ONE, mag / abs(v)) if v != 0 else mpmath.inf)
    elif e.is_Mul:
        ch = [_condition(a, env, memo) for a in e.args]
        res = (mpmath.fprod(c[0] for c in ch), 1 + mpmath.fsum(c[1] - 1 for c in ch))
    elif e.is_Pow and e.exp.is_Rational:
        vb, kb = _condition(e.base, env, memo)
        n = mpmath.mpf(e.exp.p) / e.exp.q
        res = (vb**n, 1 + abs(n) * (kb - 1))
    elif isinstance(e, sp.exp):
        va, ka = _condition(e.args[0], env, memo)
        res = (mpmath.exp(va), 1 + abs(va) * (ka - 1))
    elif isinstance(e, sp.log):
        va, ka = _condition(e.args[0], env, memo)
        res = (mpmath.log(va), 1 + (ka - 1) / abs(mpmath.log(va)))
    elif e.is_number and not e.args:           # pi, E, ...
        res = (mpmath.mpf(str(sp.N(e, MP_DPS + 10))), _ONE)
    else:
        raise NotImplementedError(f"no condition rule for {type(e).__name__}: {e}")
    memo[e] = res
    return res


class Reference:
    """SymPy expressions of one variant as high-precision callables.

    Each call returns (values, kappas): the outputs evaluated with mpmath at MP_DPS
    digits by ``lambdify`` and their cancellation condition numbers (`_condition`).
    """

    def __init__(self, rd, cg):
        from symbolic import constitutive as C
        from symbolic import system as S

        V = S.build_variant(rd, cg)
        self.nu, self.z = C.nu, C.z
        self.chis = (C.chi, S.chi1, S.chi2)
        self.chi_exprs = tuple(S.chi_derivatives(rd))
        self.fns = {}
        order = ("nu_eta", "w_eta", "u_eta", "q_eta", "psi_eta", "production", "dissipation")
        w = sp.Symbol("w", positive=True)
        self._add("coefficients", (C.r, C.mu), V.coefficients)
        self._add("local", (w, S.q) + S.PARAMS, [V.local[k] for k in order])
        indep = {"overburden": S.x, "height": S.eta_s}
        states = {"overburden": (S.eta, S.u, S.phi, S.q), "height": (S.psi, S.u, S.phi, S.q)}
        for form in FORMS:
            args = (indep[form],) + states[form] + S.PARAMS
            self._add(("rhs", form), args, V.rhs[form])
            self._add(("jac", form), args, _flat(V.jac[form]))
            res, Ja, Jb, ya, yb = V.bc[form]
            args = tuple(ya) + tuple(yb) + S.PARAMS
            self._add(("bc", form), args, res)
            self._add(("bcjac", form), args, _flat(Ja) + _flat(Jb))

    def _add(self, key, args, exprs):
        exprs = [sp.sympify(e) for e in exprs]
        full = tuple(args) + (self.nu, self.z) + self.chis
        self.fns[key] = (tuple(args), exprs, _lam(full, exprs))

    @staticmethod
    def nu_z(phi):
        """nu = nu_m expit(phi), z = expit(-phi) in high precision."""
        nu = mpmath.mpf(644) / 1000 / (1 + mpmath.exp(-phi))
        z = 1 / (1 + mpmath.exp(phi))
        return nu, z

    def __call__(self, key, values, nu=None, z=None):
        """Evaluate output group ``key`` at float ``values`` (its args in order).

        nu, z: given directly (coefficients, local rates) or, if None, from the state
        phi (or phi_a) among the arguments.
        """
        args, exprs, f = self.fns[key]
        with mpmath.workdps(MP_DPS):
            vals = [_mp(v) for v in values]
            env = {s: (v, _ONE) for s, v in zip(args, vals)}
            if nu is None:
                phi = next(v for s, v in zip(args, vals) if s.name in ("phi", "phi_a"))
                nu_v, z_v = self.nu_z(phi)
            else:
                nu_v, z_v = _mp(nu), _mp(z)
            env[self.nu], env[self.z] = (nu_v, _ONE), (z_v, _ONE)
            memo = {}
            chis = [_condition(c, env, memo) for c in self.chi_exprs]
            env.update(dict(zip(self.chis, chis)))
            out = f(*vals, nu_v, z_v, *(c[0] for c in chis))
            memo = {}
            walked = [_condition(e, env, memo) for e in exprs]
            kap = [k for _, k in walked]
            for a, (b, k) in zip(out, walked):      # the two evaluations agree
                assert abs(a - b) <= mpmath.mpf(10) ** (-MP_DPS + 6) * k * max(abs(a), _ONE), (a, b)
            return np.array([float(v) for v in out]), np.array([float(k) for k in kap])


@lru_cache(maxsize=None)
def reference(name) -> Reference:
    rd, cg = gen.VARIANTS[name]
    return Reference(rd, cg)


# ---------------------------------------------------------------------------
# random points
# ---------------------------------------------------------------------------
def random_params(rng):
    """A parameter vector p (order PARAM_NAMES) with physically built wall constants."""
    tan_a = rng.uniform(0.2, 0.9)
    cos_a = 1.0 / np.sqrt(1.0 + tan_a**2)
    N0 = rng.uniform(0.5, 40.0)
    r = rng.uniform(0.5, 1.0)
    mu = rng.uniform(0.0, 0.5)
    d_hat = rng.uniform(0.3, 2.0)
    s_hat = rng.uniform(0.0, d_hat)
    f_w = [2.0, np.pi / 2][rng.integers(2)]
    _, G1, C_w, g2a, g2b = gen_wall.wall_constants(s_hat, d_hat, rng.uniform(0.5, 1.0), rng.uniform(0, 0.5),
                                                   f_w, float(rng.integers(2)), float(rng.integers(2)))
    b0, b1, b2 = list(gen.B_READINGS.values())[rng.integers(len(gen.B_READINGS))]
    p = np.array([tan_a, cos_a, N0, r, mu, G1, C_w, g2a, g2b, b0, b1, b2], dtype=float)
    assert len(p) == len(gen.PARAM_NAMES)
    return p


def random_states(rng, form, m):
    """Independent variable values (m,) and states (4, m) in the ranges of the brief."""
    phi = rng.uniform(-8.0, 6.0, m)
    u = rng.uniform(0.0, 20.0, m)
    q = rng.uniform(-1.0, 1.0, m)
    if form == "overburden":
        t = rng.uniform(0.0, 8.0, m)
        first = rng.uniform(0.0, 60.0, m)        # eta
    else:
        t = rng.uniform(0.0, 60.0, m)            # eta
        first = rng.uniform(-4.0, 4.0, m)        # psi = ln N
    return t, np.array([first, u, phi, q])


def random_nu(rng, m):
    """Volume fractions in (1e-4, 0.64), including both ends."""
    return np.concatenate([[1e-4, 0.64], rng.uniform(1e-4, 0.64, m - 2)])


def assert_rel(actual, expected, rtol, label, kappa=None):
    """|actual - expected| <= rtol kappa |expected| entrywise (kappa = 1 if not given).

    kappa is the cancellation condition number of each expected value (`_condition`):
    exactly 1 wherever nothing cancels, so there the test is plain relative rtol.
    """
    a = np.asarray(actual, dtype=float)
    e = np.asarray(expected, dtype=float)
    k = np.ones_like(e) if kappa is None else np.broadcast_to(np.asarray(kappa, dtype=float), e.shape)
    assert a.shape == e.shape, f"{label}: shape {a.shape} != {e.shape}"
    assert np.all(np.isfinite(a)), f"{label}: non-finite values {a}"
    assert np.all(k >= 1), f"{label}: condition numbers below 1: {k}"
    err = np.abs(a - e)
    bad = ~(err <= rtol * k * np.abs(e))
    if bad.any():
        idx = np.argwhere(bad)[:5]
        detail = "; ".join(f"{tuple(int(i) for i in j)}: {a[tuple(j)]!r} vs {e[tuple(j)]!r} "
                           f"(kappa {k[tuple(j)]:.3g})" for j in idx)
        raise AssertionError(f"{label}: {int(bad.sum())} entries off by more than rtol={rtol}: {detail}")


# ---------------------------------------------------------------------------
# 2. generated == SymPy
#
# Tolerance: relative 1e-12, times the condition number kappa of the value (1 unless
# terms cancel).  Where the SymPy expression itself cancels -- a Jacobian entry that
# passes near zero, dF3/dnu near packing (kappa ~ 1e5 at nu = 0.64 for lun_savage) --
# no double-precision evaluation can be relatively accurate to 1e-12, and kappa says by
# how much.  A printing or CSE error changes a term by its own size and fails anyway.
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_coefficients_match_sympy(name, rng):
    mod, ref = _module(name), reference(name)
    nu = random_nu(rng, 6)
    z = 1.0 - nu / NU_M
    for _ in range(2):
        r, mu = rng.uniform(0.5, 1.0), rng.uniform(0.0, 0.5)
        got = np.array(mod.coefficients(nu, z, r, mu))
        assert got.shape == (len(gen.COEFFICIENT_NAMES), nu.size)
        refs = [ref("coefficients", (r, mu), nu=n, z=zz) for n, zz in zip(nu, z)]
        want = np.array([v for v, _ in refs]).T
        kap = np.array([k for _, k in refs]).T
        for k, cname in enumerate(gen.COEFFICIENT_NAMES):
            assert_rel(got[k], want[k], RTOL_SYMPY, f"{name}.coefficients {cname} (r={r}, mu={mu})", kap[k])


@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_local_rates_match_sympy(name, rng):
    mod, ref = _module(name), reference(name)
    for _ in range(2):
        p = random_params(rng)
        nu = random_nu(rng, 4)
        z = 1.0 - nu / NU_M
        w = rng.uniform(0.05, 3.0, nu.size)
        q = rng.uniform(-1.0, 1.0, nu.size)
        got = np.array(mod.local_rates(nu, z, w, q, p))
        assert got.shape == (7, nu.size)
        for k in range(nu.size):
            want, kap = ref("local", (w[k], q[k], *p), nu=nu[k], z=z[k])
            assert_rel(got[:, k], want, RTOL_SYMPY, f"{name}.local_rates at nu={nu[k]}", kap)


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_rhs_and_jac_match_sympy(name, form, rng):
    mod, ref = _module(name), reference(name)
    rhs, jac = getattr(mod, f"rhs_{form}"), getattr(mod, f"jac_{form}")
    for _ in range(2):
        p = random_params(rng)
        t, y = random_states(rng, form, 3)
        got_f, got_J = rhs(t, y, p), jac(t, y, p)
        assert got_f.shape == (4, 3) and got_J.shape == (4, 4, 3)
        for k in range(y.shape[1]):
            args = (t[k], *y[:, k], *p)
            want, kap = ref(("rhs", form), args)
            assert_rel(got_f[:, k], want, RTOL_SYMPY, f"{name}.rhs_{form} at {y[:, k]}", kap)
            want, kap = ref(("jac", form), args)
            assert_rel(got_J[:, :, k], want.reshape(4, 4), RTOL_SYMPY, f"{name}.jac_{form} at {y[:, k]}",
                       kap.reshape(4, 4))


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_bc_match_sympy(name, form, rng):
    mod, ref = _module(name), reference(name)
    bc, bc_jac = getattr(mod, f"bc_{form}"), getattr(mod, f"bc_jac_{form}")
    for _ in range(3):
        p = random_params(rng)
        _, ya = random_states(rng, form, 1)
        _, yb = random_states(rng, form, 1)
        ya, yb = ya[:, 0], yb[:, 0]
        args = (*ya, *yb, *p)
        want, kap = ref(("bc", form), args)
        got = bc(ya, yb, p)
        assert got.shape == (4,)
        assert_rel(got, want, RTOL_SYMPY, f"{name}.bc_{form} at ya={ya}", kap)
        dya, dyb = bc_jac(ya, yb, p)
        assert dya.shape == dyb.shape == (4, 4)
        want, kap = ref(("bcjac", form), args)
        assert_rel(np.hstack([dya.ravel(), dyb.ravel()]), want, RTOL_SYMPY,
                   f"{name}.bc_jac_{form} (dya then dyb, flattened) at ya={ya}", kap)


def test_wall_constants_match_sympy(rng):
    from symbolic import system as S

    inputs, outputs = S.wall_constants()
    outputs = [sp.sympify(o) for o in outputs]
    f = _lam(inputs, outputs)
    for _ in range(8):
        d_hat = rng.uniform(0.2, 2.0)
        args = (rng.uniform(0.0, d_hat), d_hat, rng.uniform(0.5, 1.0), rng.uniform(0.0, 0.5),
                [2.0, np.pi / 2][rng.integers(2)], float(rng.integers(2)), float(rng.integers(2)))
        with mpmath.workdps(MP_DPS):
            vals = [_mp(a) for a in args]
            want = [float(v) for v in f(*vals)]
            env = {s: (v, _ONE) for s, v in zip(inputs, vals)}
            memo = {}
            kap = [float(_condition(o, env, memo)[1]) for o in outputs]
        assert_rel(gen_wall.wall_constants(*args), want, RTOL_SYMPY, f"wall_constants{args}", kap)


# ---------------------------------------------------------------------------
# 3. analytic Jacobians == central finite differences
# ---------------------------------------------------------------------------
def assert_jacobian(J, J_fd, scale, label, rtol=RTOL_FD):
    """Compare column-scaled Jacobians entrywise in a mixed norm.

    With s_j = max(1, |y_j|) the natural size of an entry is |J_ij| s_j; an entry passes
    if |J_fd - J|_ij s_j <= rtol (|J_ij| s_j + max_k |J_ik| s_k), i.e. relative to itself
    or to the largest entry of its row (entries far below the row's scale are where
    finite differences lose their digits).
    """
    J = np.asarray(J, float)
    J_fd = np.asarray(J_fd, float)
    Js = np.abs(J) * scale
    err = np.abs(J_fd - J) * scale
    rowmax = Js.max(axis=1, keepdims=True)
    bad = ~(err <= rtol * (Js + rowmax))
    if bad.any():
        idx = np.argwhere(bad)[:5]
        detail = "; ".join(f"[{i},{j}]: analytic {J[i, j]!r} vs FD {J_fd[i, j]!r}" for i, j in idx)
        raise AssertionError(f"{label}: {int(bad.sum())} entries disagree: {detail}")


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_jacobian_matches_finite_differences(name, form, rng):
    mod = _module(name)
    rhs, jac = getattr(mod, f"rhs_{form}"), getattr(mod, f"jac_{form}")
    for _ in range(3):
        p = random_params(rng)
        t, y = random_states(rng, form, 6)
        J = jac(t, y, p)
        scale = np.maximum(1.0, np.abs(y))           # (4, m)
        J_fd = np.empty_like(J)
        for j in range(4):
            h = FD_STEP * scale[j]
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            J_fd[:, j, :] = (rhs(t, yp, p) - rhs(t, ym, p)) / (2 * h)
        for k in range(y.shape[1]):
            assert_jacobian(J[:, :, k], J_fd[:, :, k], scale[:, k], f"{name}.jac_{form} at y={y[:, k]}")


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_bc_jacobian_matches_finite_differences(name, form, rng):
    mod = _module(name)
    bc, bc_jac = getattr(mod, f"bc_{form}"), getattr(mod, f"bc_jac_{form}")
    for _ in range(6):
        p = random_params(rng)
        _, ya = random_states(rng, form, 1)
        _, yb = random_states(rng, form, 1)
        y = np.concatenate([ya[:, 0], yb[:, 0]])
        dya, dyb = bc_jac(y[:4], y[4:], p)
        J = np.hstack([dya, dyb])
        scale = np.maximum(1.0, np.abs(y))
        J_fd = np.empty((4, 8))
        for j in range(8):
            h = FD_STEP * scale[j]
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            J_fd[:, j] = (bc(yp[:4], yp[4:], p) - bc(ym[:4], ym[4:], p)) / (2 * h)
        assert_jacobian(J, J_fd, scale, f"{name}.bc_jac_{form} at ya={y[:4]}, yb={y[4:]}")


@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_coefficient_derivatives_match_finite_differences(name, rng):
    """dG/dnu and dF_i/dnu against central differences of G and F_i.

    Mixed norm: |FD - d| <= 1e-6 (|d| + |F|/l), l = min(nu, nu_m - nu) the distance to
    the nearest singular end, on which F varies.
    """
    mod = _module(name)
    names = list(gen.COEFFICIENT_NAMES)
    pairs = [("G", "dG_dnu")] + [(f"F{i}", f"dF{i}_dnu") for i in range(4)]
    nu = random_nu(rng, 10)
    ell = np.minimum(nu, NU_M - nu)
    h = FD_STEP * ell
    for _ in range(2):
        r, mu = rng.uniform(0.5, 1.0), rng.uniform(0.0, 0.5)

        def coef(n):
            return dict(zip(names, mod.coefficients(n, 1.0 - n / NU_M, r, mu)))

        c, cp, cm = coef(nu), coef(nu + h), coef(nu - h)
        for f, df in pairs:
            fd = (cp[f] - cm[f]) / (2 * h)
            tol = RTOL_FD * (np.abs(c[df]) + np.abs(c[f]) / ell)
            bad = ~(np.abs(fd - c[df]) <= tol)
            assert not bad.any(), (f"{name}: {df} at nu={nu[bad]} (r={r}, mu={mu}): analytic {c[df][bad]} "
                                   f"vs FD {fd[bad]}")
