"""The generated numerics: regeneration, agreement with SymPy, analytic Jacobians.

* Regeneration is byte-for-byte reproducible; the recorded input hashes are current (a
  cheap check, no derivation); an edit of a symbolic input shows up, an edit of a comment
  does not.
* Every generated function equals the SymPy expression it was printed from, evaluated
  independently (``lambdify`` to mpmath at 40 digits, no CSE), to relative 1e-12
  times the value's cancellation condition number (1 where nothing cancels; see §2).
* Every analytic Jacobian equals central finite differences of the generated function.

A "variant" below is the system with or without the concentration-gradient flux (the
parameter ``cg_flux`` = 1 or 0 of the one generated system) used with one closure module (a
radial distribution), as the solver uses them.
"""
from __future__ import annotations

import importlib
import math
import os
import shutil
import subprocess
import sys
from functools import lru_cache, partial
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from bvp_chute import _generated as gen

ROOT = Path(__file__).resolve().parents[1]
GEN_DIR = ROOT / "bvp_chute" / "_generated"

VARIANTS = {f"{rd}{'_cgflux' if cg else ''}": (rd, cg) for rd in gen.RADIAL_DISTRIBUTIONS for cg in (False, True)}
VARIANT_NAMES = tuple(VARIANTS)
FORMS = ("overburden", "height")
NU_M = 0.644
MP_DPS = 40
RTOL_SYMPY = 1e-12
RTOL_FD = 1e-6
FD_STEP = 1e-6


class _Bound:
    """The generated functions of one variant (the system, the coefficients, the wall's boundary
    conditions) with one closure bound, called like them minus ``closure``; ``cg_flux`` is the
    variant's flux option, which ``random_params`` puts into p."""

    def __init__(self, modules, closure, cg_flux):
        self.modules, self.closure, self.cg_flux = modules, closure, cg_flux

    def __getattr__(self, name):
        for m in self.modules:
            if hasattr(m, name):
                return partial(getattr(m, name), closure=self.closure)
        raise AttributeError(name)


def _module(name):
    rd, cg = VARIANTS[name]
    mods = [importlib.import_module(f"bvp_chute._generated.{m}") for m in ("system", "coefficients", "wall_bumpy")]
    return _Bound(mods, importlib.import_module(f"bvp_chute._generated.chi_{rd}"), cg)


# ---------------------------------------------------------------------------
# 1. Regeneration
# ---------------------------------------------------------------------------
def _file_names(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir() if p.is_file() and p.suffix == ".py"}


def test_recorded_input_hashes_are_current():
    """The cheap staleness check: every generated module's INPUT_HASH matches its sources."""
    from symbolic import codegen
    assert codegen.stale(GEN_DIR) == [], "run `python -m symbolic generate`"
    assert _file_names(GEN_DIR) == {f"{n}.py" for n in codegen.module_names()}


def test_cheap_modules_regenerate_byte_identical():
    """The index and the closure modules (a fraction of a second to generate) match byte for byte;
    the systems and the wall module are compared by the slow full regeneration."""
    from symbolic import codegen
    for name in codegen.module_names():
        if name in ("__init__", "dop853") or name.startswith("chi_"):
            assert codegen.module_text(name) == (GEN_DIR / f"{name}.py").read_text(), name


def test_dop853_tableau_is_scipys_and_of_order_8():
    """The census's Runge-Kutta tableau (generated so that a census imports no SciPy) is SciPy's DOP853
    bit for bit, and works as an 8th-order method on its own: y' = cos(t) y, y(0) = 1 (y = exp(sin t),
    which uses the nodes C too) over [0, 2] with n and 2n fixed steps loses a factor 2^8 in error."""
    from scipy.integrate import DOP853
    from bvp_chute._generated import dop853 as T
    for k in ("C", "A", "B", "E3", "E5"):
        got, want = getattr(T, k), getattr(DOP853, k)
        assert got.shape == want.shape and got.dtype == want.dtype, k
        assert np.array_equal(got, want), k
    assert (T.N_STAGES, T.ORDER, T.ERROR_ESTIMATOR_ORDER) == (DOP853.n_stages, DOP853.order,
                                                              DOP853.error_estimator_order)

    def solve(n):
        h, t, y = 2.0 / n, 0.0, 1.0
        for _ in range(n):
            K = np.zeros(T.N_STAGES)
            for i in range(T.N_STAGES):
                K[i] = math.cos(t + T.C[i] * h) * (y + h * (T.A[i, :i] @ K[:i]))
            y, t = y + h * (T.B @ K), t + h
        return abs(y - math.exp(math.sin(2.0)))

    e = [solve(n) for n in (2, 4, 8)]
    orders = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
    assert all(7.5 < q < 9.5 for q in orders), (e, orders)
    # the 5th-order estimator is zero on a constant rate (its weights sum to 0), as an error estimate must be
    assert abs(T.E5.sum()) < 1e-15 and abs(T.E3.sum()) < 1e-15


def test_expit_is_the_logistic_function_without_overflow():
    """The generated coefficients' expit (NumPy only, so that the model imports no SciPy) is
    1/(1 + e^-x) to 2 ulp against mpmath at 40 digits over |x| <= 1000, without overflow at the ends,
    and agrees with SciPy's expit to 4 ulp."""
    from scipy.special import expit as scipy_expit
    from bvp_chute._generated.coefficients import expit
    x = np.concatenate([np.linspace(-40.0, 40.0, 801), [-1000.0, -745.0, -700.0, -50.0, 50.0, 700.0, 1000.0, 0.0]])
    with np.errstate(over="raise", invalid="raise", divide="raise"):     # e^-|x| may underflow, to 0 rightly
        got = expit(x)
    with mpmath.workdps(MP_DPS):
        want = np.array([float(1 / (1 + mpmath.exp(-mpmath.mpf(v)))) for v in x])
    tiny = want == 0.0
    assert np.array_equal(got[tiny], want[tiny])
    ulp = np.spacing(np.abs(want[~tiny]))
    assert np.max(np.abs(got[~tiny] - want[~tiny]) / ulp) <= 2.0
    # SciPy's expit (1/(1 + exp(-x)) for every x) carries its own rounding: 4 ulp between the two
    assert np.max(np.abs(got - scipy_expit(x)) / np.maximum(np.spacing(np.abs(want)), 5e-324)) <= 4.0
    assert isinstance(expit(0.5), np.floating) and expit(0.5) == 1.0 / (1.0 + math.exp(-0.5))


@pytest.mark.slow
def test_regeneration_is_byte_identical(tmp_path):
    from symbolic import codegen

    out = tmp_path / "generated"
    written = codegen.generate(out, force=True)
    assert {p.name for p in written} == _file_names(out)
    assert _file_names(out) == _file_names(GEN_DIR), "generated file set differs from bvp_chute/_generated"
    differing = sorted(n for n in _file_names(GEN_DIR)
                       if (GEN_DIR / n).read_bytes() != (out / n).read_bytes())
    assert not differing, (f"regenerated files differ from the committed ones: {differing}; "
                           "run `python -m symbolic generate`")
    # a second run rebuilds nothing (the hashes are current) and rewrites no file
    mtimes = {p: p.stat().st_mtime_ns for p in out.iterdir()}
    codegen.generate(out)
    assert {p: p.stat().st_mtime_ns for p in out.iterdir()} == mtimes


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
(out / "system.py").write_text(cg.system_module())
(out / "coefficients.py").write_text(cg.coefficients_module())
(out / "wall_bumpy.py").write_text(cg.wall_module("bumpy"))
(out / "chi_ma_ahmadi.py").write_text(cg.chi_module("ma_ahmadi"))
"""


def _copy_symbolic(tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(ROOT / "symbolic", copy / "symbolic", ignore=shutil.ignore_patterns("__pycache__", "report*"))
    return copy


def _regenerate_from(copy, out):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(copy)
    proc = subprocess.run([sys.executable, "-c", _MUTATION_SCRIPT, str(out)], cwd=copy, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.slow
def test_edited_input_changes_regeneration(tmp_path):
    """Change beta_0 = 0.0853 rho_0 d of (9) in a copy of symbolic/ and regenerate from it."""
    copy = _copy_symbolic(tmp_path)
    cons = copy / "symbolic" / "constitutive.py"
    text = cons.read_text()
    old = "BETA0_COEF = sp.Rational(853, 10000)"
    assert text.count(old) == 1, "beta_0 definition not found where expected"
    cons.write_text(text.replace(old, "BETA0_COEF = sp.Rational(854, 10000)"))
    out = tmp_path / "out"
    _regenerate_from(copy, out)

    # beta_0 enters F1, F3, k3, k_cg: the coefficients' code changes, not only the hash
    new = (out / "coefficients.py").read_text()
    committed = (GEN_DIR / "coefficients.py").read_text()
    assert _hash_line(new) != _hash_line(committed)
    assert _without_hash(new) != _without_hash(committed)
    # the system and the wall conditions are written in the coefficients: their hashes change
    # (their inputs did), their code does not
    for name in ("system.py", "wall_bumpy.py"):
        new, committed = (out / name).read_text(), (GEN_DIR / name).read_text()
        assert _hash_line(new) != _hash_line(committed), name
        assert _without_hash(new) == _without_hash(committed), name
    # a closure does not depend on constitutive.py (beyond nu_m): untouched
    assert (out / "chi_ma_ahmadi.py").read_text() == (GEN_DIR / "chi_ma_ahmadi.py").read_text()


def test_a_comment_or_docstring_edit_changes_no_hash(tmp_path):
    copy = _copy_symbolic(tmp_path)
    for name in ("constitutive.py", "wall.py", "walls.py", "system.py", "closures.py"):
        f = copy / "symbolic" / name
        text = f.read_text()
        f.write_text(text.replace('"""', '"""An edited docstring. ', 1) + "\n# an added comment\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(copy)
    code = ("import sys, symbolic.codegen as cg\n"
            "print('\\n'.join(f'{n} {cg.input_hash(n)}' for n in cg.module_names()))\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=copy, env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    from symbolic import codegen
    got = dict(line.split() for line in proc.stdout.splitlines())
    assert got == {n: codegen.input_hash(n) for n in codegen.module_names()}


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

    def __init__(self, rd, cg, switched=False):
        from symbolic import closures as Cl
        from symbolic import constitutive as C
        from symbolic import system as S

        V = S.build_system(cg, switched)          # switched: with the form switches' parameters
        self.nu, self.z = C.nu, C.z
        self.chis = (C.chi, S.chi1, S.chi2)
        self.chi_exprs = tuple(Cl.chi_derivatives(rd))
        self.fns = {}
        order = ("nu_eta", "w_eta", "u_eta", "q_eta", "psi_eta", "production", "dissipation")
        w = sp.Symbol("w", positive=True)
        defs = S.build_factored().definitions      # with the bulk form switches at their derived values
        self._add("coefficients", (C.r, C.mu), [defs[n].subs(S.FORM_DERIVED) for n in gen.COEFFICIENT_NAMES])
        self._add("local", (w, S.q) + S.PARAMS, [V.local[k] for k in order])
        indep = {"overburden": S.x, "height": S.eta_s}
        states = {"overburden": (S.eta, S.u, S.phi, S.q), "height": (S.psi, S.u, S.phi, S.q)}
        for form in FORMS:
            args = (indep[form],) + states[form] + S.PARAMS
            self._add(("rhs", form), args, V.rhs[form])
            self._add(("jac", form), args, _flat(V.jac[form]))
            res, Ja, Jb, ya, yb = V.bc[form]
            args = tuple(ya) + tuple(yb) + S.PARAMS + BUMPY_K_SYMBOLS()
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
    rd, cg = VARIANTS[name]
    return Reference(rd, cg)


# ---------------------------------------------------------------------------
# random points
# ---------------------------------------------------------------------------
#: the numbers of the form switches (``_generated.FORM_SWITCHES``): every one derived, or every one printed
FORMS_DERIVED = tuple(v[gen.FORM_DEFAULTS[n]] for n, (_, v) in gen.FORM_SWITCHES.items())
FORMS_PRINTED = tuple(v[[k for k in v if k != gen.FORM_DEFAULTS[n]][0]] for n, (_, v) in gen.FORM_SWITCHES.items())


def BUMPY_K_SYMBOLS():
    from symbolic import walls as Wa
    return tuple(Wa.WALLS["bumpy"].constants())


def random_params(rng, cg_flux=False, forms=FORMS_DERIVED):
    """A core parameter vector p (order PARAM_NAMES: no wall constant) with the flux option ``cg_flux``
    and the form switches' numbers ``forms``."""
    tan_a = rng.uniform(0.2, 0.9)
    cos_a = 1.0 / np.sqrt(1.0 + tan_a**2)
    N0 = rng.uniform(0.5, 40.0)
    r = rng.uniform(0.5, 1.0)
    mu = rng.uniform(0.0, 0.5)
    p = np.array([tan_a, cos_a, N0, r, mu, float(cg_flux), *forms], dtype=float)
    assert len(p) == len(gen.PARAM_NAMES)
    return p


def random_wall_inputs(rng, wall):
    """Physical inputs of a wall's ``constants`` (its INPUTS, in order)."""
    if wall == "bumpy":
        d_hat = rng.uniform(0.3, 2.0)
        b = list(gen.B_READINGS.values())[rng.integers(len(gen.B_READINGS))]
        return (rng.uniform(0.0, d_hat), d_hat, rng.uniform(0.5, 1.0), rng.uniform(0, 0.5),
                [2.0, np.pi / 2][rng.integers(2)], float(rng.integers(2)), float(rng.integers(2)), *b)
    if wall == "johnson_jackson":
        return (rng.uniform(0.01, 1.0), rng.uniform(0.5, 1.0))
    return (rng.uniform(0.05, 0.5), rng.uniform(0.5, 1.0))


def random_k(rng, wall="bumpy"):
    """The constant vector k of a wall from random physical inputs."""
    mod = importlib.import_module(f"bvp_chute._generated.wall_{wall}")
    return mod.constants(*random_wall_inputs(rng, wall))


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
@pytest.mark.slow      # 9 s for one closure; the fast suite checks the coefficients through the system, its
#                        Jacobian and the boundary conditions against the written-out SymPy (below) and their
#                        derivatives against finite differences (section 3)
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
        p = random_params(rng, mod.cg_flux)
        nu = random_nu(rng, 4)
        z = 1.0 - nu / NU_M
        w = rng.uniform(0.05, 3.0, nu.size)
        q = rng.uniform(-1.0, 1.0, nu.size)
        got = np.array(mod.local_rates(nu, z, w, q, p))
        assert got.shape == (7, nu.size)
        for k in range(nu.size):
            want, kap = ref("local", (w[k], q[k], *p), nu=nu[k], z=z[k])
            assert_rel(got[:, k], want, RTOL_SYMPY, f"{name}.local_rates at nu={nu[k]}", kap)


def _agrees(ref, key, args, got, what):
    """``got`` (generated, double) against the SymPy reference ``ref(key, args)`` (40 digits),
    to RTOL_SYMPY times each entry's cancellation condition number."""
    want, kap = ref(key, args)
    got = np.asarray(got)
    assert_rel(got, np.reshape(want, got.shape), RTOL_SYMPY, what, np.reshape(kap, got.shape))


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_system_and_boundary_conditions_match_sympy(name, form, rng):
    """rhs and its Jacobian at random states, then the boundary conditions and theirs."""
    mod, ref = _module(name), reference(name)
    rhs, jac = getattr(mod, f"rhs_{form}"), getattr(mod, f"jac_{form}")
    for _ in range(2):
        p = random_params(rng, mod.cg_flux)
        t, y = random_states(rng, form, 3)
        got_f, got_J = rhs(t, y, p), jac(t, y, p)
        assert got_f.shape == (4, 3) and got_J.shape == (4, 4, 3)
        for k in range(y.shape[1]):
            args = (t[k], *y[:, k], *p)
            _agrees(ref, ("rhs", form), args, got_f[:, k], f"{name}.rhs_{form} at {y[:, k]}")
            _agrees(ref, ("jac", form), args, got_J[:, :, k], f"{name}.jac_{form} at {y[:, k]}")
    bc, bc_jac = getattr(mod, f"bc_{form}"), getattr(mod, f"bc_jac_{form}")
    for _ in range(3):
        p, k = random_params(rng, mod.cg_flux), random_k(rng)
        _, ya = random_states(rng, form, 1)
        _, yb = random_states(rng, form, 1)
        ya, yb = ya[:, 0], yb[:, 0]
        args = (*ya, *yb, *p, *k)
        got = bc(ya, yb, p, k)
        assert got.shape == (4,)
        _agrees(ref, ("bc", form), args, got, f"{name}.bc_{form} at ya={ya}")
        dya, dyb = bc_jac(ya, yb, p, k)
        assert dya.shape == dyb.shape == (4, 4)
        _agrees(ref, ("bcjac", form), args, np.hstack([dya.ravel(), dyb.ravel()]),
                f"{name}.bc_jac_{form} (dya then dyb, flattened) at ya={ya}")


WALL_NAMES = tuple(gen.WALLS)


@pytest.mark.parametrize("wall", WALL_NAMES)
def test_wall_constants_match_sympy(wall, rng):
    """Every wall's generated ``constants`` against its SymPy constants (symbolic/walls.py) in 40 digits."""
    from symbolic import walls as Wa

    W = Wa.WALLS[wall]
    outputs = [sp.sympify(o) for o in W.constants().values()]
    f = _lam(W.inputs, outputs)
    mod = importlib.import_module(f"bvp_chute._generated.wall_{wall}")
    assert mod.INPUTS == tuple(s.name for s in W.inputs)
    for _ in range(8):
        args = random_wall_inputs(rng, wall)
        with mpmath.workdps(MP_DPS):
            vals = [_mp(a) for a in args]
            want = [float(v) for v in f(*vals)]
            env = {s: (v, _ONE) for s, v in zip(W.inputs, vals)}
            memo = {}
            kap = [float(_condition(o, env, memo)[1]) for o in outputs]
        assert_rel(mod.constants(*args), want, RTOL_SYMPY, f"{wall}.constants{args}", kap)


@pytest.mark.parametrize("wall", WALL_NAMES)
@pytest.mark.parametrize("rd", list(gen.RADIAL_DISTRIBUTIONS))
def test_wall_conditions_match_sympy(rd, wall, rng):
    """Each wall's generated slip, energy flux (and its parts a + b w), boundary residuals and census
    residual equal its SymPy expressions (symbolic/system.py build_wall, symbolic/topdown.py), evaluated
    at the generated coefficients (checked against SymPy above); the slip equals what the boundary
    residual subtracts from u, the flux what it subtracts from q."""
    from symbolic import system as S
    from symbolic import topdown as TD
    from symbolic import walls as Wa

    Wsys = S.build_wall(wall)
    mod = importlib.import_module(f"bvp_chute._generated.wall_{wall}")
    closure = importlib.import_module(f"bvp_chute._generated.chi_{rd}")
    csyms = tuple(S.COEFFICIENT_SYMBOLS[n] for n in gen.COEFFICIENT_NAMES)
    ks = tuple(Wa.WALLS[wall].constants())
    base = (S.nu, S.z, Wa.w, Wa.U_W) + S.PARAMS + ks + csyms
    f = _lam(base, [Wsys.slip, Wsys.flux, *Wsys.flux_parts])
    r_e, dr_e = TD.wall_residual(wall)
    f_r = _lam((TD.s, TD.Qh) + base, [r_e, dr_e])
    system = _module(rd)
    for _ in range(6):
        p, k = random_params(rng), random_k(rng, wall)
        nu = rng.uniform(1e-3, 0.63)
        z = 1 - nu / NU_M
        ww, u = rng.uniform(0.05, 3.0), rng.uniform(-1.0, 5.0)
        c = system.coefficients(nu, z, p[3], p[4])
        sv, Qv = rng.uniform(-3.0, 3.0), rng.uniform(-0.5, 0.5)
        with mpmath.workdps(MP_DPS):
            vals = [_mp(v) for v in (nu, z, ww, u, *p, *k, *(float(x) for x in c))]
            want = [float(v) for v in f(*vals)]
            want_r = [float(v) for v in f_r(_mp(sv), _mp(Qv), *vals)]
        got = [float(mod.slip(nu, z, ww, p, k, closure)[0]), float(mod.energy_flux(u, ww, nu, z, p, k, closure)[0]),
               *(float(v) for v in mod.energy_flux_parts(u, nu, z, p, k, closure))]
        # a sum of terms can cancel: compare in absolute terms against the largest term's size
        scale = max(1.0, max(abs(v) for v in want))
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * scale), (wall, got, want)
        assert got[1] == pytest.approx(got[2] + got[3] * ww, rel=1e-12, abs=1e-12 * scale)
        phi = float(np.log(nu / (NU_M - nu)))
        rr = mod.wall_residual(sv, phi, Qv, p, k, closure)
        assert np.allclose([float(np.asarray(v)) for v in rr], want_r, rtol=1e-11, atol=1e-11 * max(1, abs(want_r[0])))
        # the boundary residuals: 1 is u_a - slip, 2 is q_a - flux, with w_a = (N0/G(nu_a))^1/2
        cd = dict(zip(gen.COEFFICIENT_NAMES, c))
        w_a = float(np.sqrt(p[2] / cd["G"]))
        ya = np.array([0.0, u, phi, 0.0])
        res = mod.bc_overburden(ya, ya, p, k, closure)
        slip_a = float(mod.slip(nu, z, w_a, p, k, closure)[0])
        assert u - res[1] == pytest.approx(slip_a, rel=1e-12, abs=1e-12 * max(1.0, abs(slip_a)))
        flux_a = float(mod.energy_flux(u, w_a, nu, z, p, k, closure)[0])
        assert -res[2] == pytest.approx(flux_a, rel=1e-11, abs=1e-11 * max(1.0, abs(flux_a)))


@pytest.mark.parametrize("wall", WALL_NAMES)
@pytest.mark.parametrize("form", FORMS)
def test_wall_bc_jacobians_match_finite_differences(wall, form, rng):
    """Every wall's d bc/d (ya, yb) against central differences of its generated bc."""
    mod = importlib.import_module(f"bvp_chute._generated.wall_{wall}")
    closure = importlib.import_module("bvp_chute._generated.chi_ma_ahmadi")
    bc, bc_jac = getattr(mod, f"bc_{form}"), getattr(mod, f"bc_jac_{form}")
    for _ in range(8):
        p, k = random_params(rng), random_k(rng, wall)
        y = np.concatenate([random_states(rng, form, 1)[1][:, 0], random_states(rng, form, 1)[1][:, 0]])
        scale = np.maximum(1.0, np.abs(y))
        J = np.hstack(bc_jac(y[:4], y[4:], p, k, closure))
        J_fd = central_differences(lambda yy: bc(yy[:4], yy[4:], p, k, closure), y, scale)
        assert_jacobian(J, J_fd, scale, f"{wall}.bc_jac_{form} at ya={y[:4]}")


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


def central_differences(f, y, scale):
    """d f/d y_j by central differences with steps FD_STEP scale_j, stacked along axis 1.

    ``y`` is (n,) or (n, m); f maps it to (k,) or (k, m).
    """
    cols = []
    for j in range(y.shape[0]):
        h = FD_STEP * scale[j]
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        cols.append((f(yp) - f(ym)) / (2 * h))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("forms", ["derived", "printed"])
@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_jacobians_match_finite_differences(name, form, forms, rng):
    """d rhs/d y at random states, then d bc/d (ya, yb) at random end states, against central
    differences of the generated rhs and bc; with every form switch derived, and every one printed."""
    mod = _module(name)
    fv = FORMS_DERIVED if forms == "derived" else FORMS_PRINTED
    checks = []           # (analytic, finite differences, column scales, label)
    rhs, jac = getattr(mod, f"rhs_{form}"), getattr(mod, f"jac_{form}")
    for _ in range(3):
        p = random_params(rng, mod.cg_flux, fv)
        t, y = random_states(rng, form, 6)
        scale = np.maximum(1.0, np.abs(y))           # (4, m)
        J, J_fd = jac(t, y, p), central_differences(lambda yy: rhs(t, yy, p), y, scale)
        checks += [(J[:, :, k], J_fd[:, :, k], scale[:, k], f"{name}.jac_{form} at y={y[:, k]}")
                   for k in range(y.shape[1])]
    bc, bc_jac = getattr(mod, f"bc_{form}"), getattr(mod, f"bc_jac_{form}")
    for _ in range(6):
        p, k = random_params(rng, mod.cg_flux, fv), random_k(rng)
        y = np.concatenate([random_states(rng, form, 1)[1][:, 0], random_states(rng, form, 1)[1][:, 0]])
        scale = np.maximum(1.0, np.abs(y))
        J = np.hstack(bc_jac(y[:4], y[4:], p, k))
        J_fd = central_differences(lambda yy: bc(yy[:4], yy[4:], p, k), y, scale)
        checks.append((J, J_fd, scale, f"{name}.bc_jac_{form} at ya={y[:4]}, yb={y[4:]}"))
    for J, J_fd, scale, label in checks:
        assert_jacobian(J, J_fd, scale, label)


@pytest.mark.parametrize("forms", ["derived", "printed"])
@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_coefficient_derivatives_match_finite_differences(name, forms, rng):
    """Each nu-derivative among the coefficients against central differences of its function.

    Mixed norm: |FD - d| <= 1e-6 (|d| + |F|/l), l = min(nu, nu_m - nu) the distance to
    the nearest singular end, on which F varies.
    """
    mod = _module(name)
    names = list(gen.COEFFICIENT_NAMES)
    pairs = [("G", "dG_dnu"), ("dG_dnu", "d2G_dnu2"), ("chi", "dchi_dnu"), ("k_cg", "dk_cg_dnu")] + [
        (f"F{i}", f"dF{i}_dnu") for i in range(4)]
    nu = random_nu(rng, 10)
    ell = np.minimum(nu, NU_M - nu)
    h = FD_STEP * ell
    for _ in range(2):
        r, mu = rng.uniform(0.5, 1.0), rng.uniform(0.0, 0.5)

        bulk = (0.0, 0.0, 0.0) if forms == "derived" else (1.0, 1.0, 1.0)

        def coef(n):
            return dict(zip(names, mod.coefficients(n, 1.0 - n / NU_M, r, mu, **dict(zip(gen.BULK_PARAM_NAMES, bulk)))))

        c, cp, cm = coef(nu), coef(nu + h), coef(nu - h)
        for f, df in pairs:
            fd = (cp[f] - cm[f]) / (2 * h)
            tol = RTOL_FD * (np.abs(c[df]) + np.abs(c[f]) / ell)
            bad = ~(np.abs(fd - c[df]) <= tol)
            assert not bad.any(), (f"{name}: {df} at nu={nu[bad]} (r={r}, mu={mu}): analytic {c[df][bad]} "
                                   f"vs FD {fd[bad]}")
