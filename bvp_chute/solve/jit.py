"""The census's trajectories compiled: the same integration as :func:`bvp_chute.solve.topdown.fly`, one
trajectory at a time in machine code (optional; needs numba).

Why: :func:`~bvp_chute.solve.topdown.fly` advances every trajectory of a batch by one NumPy call per
Runge-Kutta stage.  Its cost is the number of those calls (about 1,600 for figure 9's scene, the
trajectories' step counts being set by the physics near the wall), each some 0.3-0.5 ms of
interpreter overhead whatever the batch size: about 0.8 s per batch.  Compiled, one evaluation of
the rates is some 0.1 microsecond, and a trajectory costs what its own steps cost.

What is compiled is the generated code itself, not a transcription: the closures' ``chi1`` and
``chi2`` (``closure_index``, every registered closure selected by its index), the coefficients'
``values_of`` and ``coefficients_of``, the top-down rates ``rhs_topdown_of`` and the walls' residuals
``wall_index.residual_of`` (every registered wall selected by its index, its constants k a tuple
passed beside the parameters; arithmetic only, see :mod:`symbolic.codegen`), called with scalars.  The integrator is :func:`fly`'s algorithm line for
line (the DOP853 pair, the PI step control, the stops, the dilute and packed limits, the blow-up
and step-collapse ends); tests/test_jit.py checks that the two agree to the integration's
tolerance, node for node, state for state.

It is used where numba imports and ``BVP_CHUTE_JIT`` is not ``0``; otherwise :func:`fly` runs in
NumPy (:data:`ENABLED`, :func:`available`).  Compilation happens once per process and closure, at
first use (about 2-4 s; the benchmark script reports it separately).
"""
from __future__ import annotations

import functools
import hashlib
import importlib.util
import math
import os
import signal
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _generated as gen
from .._generated import dop853 as DOP853
from .._generated import closure_index, wall_index
from .._generated import coefficients as gen_co
from .._generated import topdown as gen_td
from ..model import NU_M

#: optional: the package works, more slowly, without it; imported at the first compiled call (an
#: import of numba costs some 0.15 s that a command without a census need not pay)
numba = None
_INSTALLED = importlib.util.find_spec("numba") is not None
#: environment switch: BVP_CHUTE_JIT=0 runs the census in NumPy even where numba is installed
ENABLED = _INSTALLED and os.environ.get("BVP_CHUTE_JIT", "1") != "0"


def available() -> bool:
    """Whether the compiled trajectories are used (numba installed and ``BVP_CHUTE_JIT`` not 0)."""
    return ENABLED


def why_not() -> str:
    """Why the compiled trajectories are not used ('' if they are)."""
    if not _INSTALLED:
        return "numba is not installed (pip install 'bvp_chute[fast]')"
    if not ENABLED:
        return "BVP_CHUTE_JIT=0"
    return ""


_C = np.ascontiguousarray(DOP853.C, dtype=float)
_A = np.ascontiguousarray(DOP853.A, dtype=float)
_B = np.ascontiguousarray(DOP853.B, dtype=float)
_E3 = np.ascontiguousarray(DOP853.E3, dtype=float)
_E5 = np.ascontiguousarray(DOP853.E5, dtype=float)
_STAGES = int(DOP853.N_STAGES)
_EXPONENT = 1.0 / (DOP853.ERROR_ESTIMATOR_ORDER + 1)

#: the closures, in the order of their index ``cid`` (the generated ``closure_index``: every registered
#: closure, so a new one needs no edit here); the walls likewise, by ``wid`` (``wall_index``)
CLOSURES = closure_index.NAMES
WALLS = wall_index.NAMES
_NU_M = float(NU_M)
#: where r, mu and the bulk switches sit in the parameter vector (as ``values_at_phi`` reads them)
_IR, _IMU = gen.PARAM_NAMES.index("r"), gen.PARAM_NAMES.index("mu")
_IB0, _IB1, _IB2 = (gen.PARAM_NAMES.index(n) for n in gen.BULK_PARAM_NAMES)
#: where G = nu F0 sits among the values (``VALUE_NAMES``)
_IG = gen.VALUE_NAMES.index("G")
_COMPILED = False
#: the functions compiled, callees first (their plain-Python definitions below are the source)
_NAMES = ("_nu_z", "_chi1", "_chi2", "_values_of", "_coefficients_of", "_rates_of", "_residual_of", "_rhs", "_step",
          "_finite", "_one", "_integrate", "_restep", "_rhs_points", "_residual_points", "_G_points", "_sign",
          "_target", "_hermite_start", "_solve_brackets", "_residual_extrema")


_chi1 = closure_index.chi1
_chi2 = closure_index.chi2
_values_of = gen_co.values_of
_coefficients_of = gen_co.coefficients_of
_rates_of = gen_td.rhs_topdown_of
_residual_of = wall_index.residual_of


def cache_dir() -> Path:
    """Where the compiled code is kept between processes: a folder named by a hash of every source
    it is compiled from (this module, the generated modules it calls) and of the numba version, so
    that regenerated code is never served from an old compilation (numba's own cache checks only
    the calling function's file).  Under $NUMBA_CACHE_DIR if set, else the user cache folder."""
    import numba as nb
    h = hashlib.sha256(nb.__version__.encode())
    for mod in (sys.modules[__name__], gen_co, gen_td, closure_index, wall_index, DOP853):
        h.update(Path(mod.__file__).read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "bvp_chute")
    return Path(base) / f"numba-{h.hexdigest()[:16]}"


def _compile():
    """Replace the plain-Python functions of ``_NAMES`` by numba dispatchers (compiled at first call,
    kept in :func:`cache_dir`)."""
    global _COMPILED, numba
    if _COMPILED:
        return
    import numba
    where = str(cache_dir())
    g = globals()
    old = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = where          # read when each dispatcher's cache is set up, then restored
    try:
        for name in _NAMES:
            g[name] = numba.njit(cache=True, error_model="numpy")(g[name])
    finally:
        numba.config.CACHE_DIR = old
    _COMPILED = True


def _interruptible(fn, *args):
    """Call a compiled function with SIGINT held back until it returns; a Ctrl-C then is raised as
    KeyboardInterrupt at once, in Python, as anywhere else.

    Compiled code does not stop for a signal: were SIGINT delivered while it runs (or while numba
    compiles or loads it), Python's handler would set the exception inside it, and numba would report
    it on return as a SystemError ("returned a result with an exception set"), or lose it in an LLVM
    callback -- an interrupt would look like a failed computation (a study's cell marked "error") or
    be ignored.  Off the main thread (no signal is handled there) the call is made as it is, and a
    SystemError caused by an interrupt is still raised as KeyboardInterrupt."""
    hold = hasattr(signal, "pthread_sigmask") and threading.current_thread() is threading.main_thread()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if hold else None
    try:
        return fn(*args)
    except SystemError as e:
        if _interrupted(e):
            raise KeyboardInterrupt from None
        raise
    finally:
        if hold:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _interrupted(e) -> bool:
    """Whether an exception chain holds a KeyboardInterrupt (numba wraps it in SystemErrors)."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


@dataclass(frozen=True)
class Compiled:
    """The compiled functions of one closure and one wall, their indexes and the limits bound
    (:func:`compiled`); P is the core parameter tuple, K the wall's constants (a tuple).

    ``integrate(s0, y0, f0, stops, s_end, rtol, atol, quadratures, max_steps, P, cap)`` is fly's loop
    for every trajectory; ``restep(s0, y0, f0, h, P)`` one step from given nodes; ``rates(s, y, P)``
    with s (n,), y (n, 5) returns (n, 5) as :meth:`TopDown.rhs`; ``residual(s, phi, Qh, P, K)`` returns
    r and dr/dphi as :meth:`TopDown.residual`; ``G(phi, P)`` returns G = nu F0 (phi clipped alike);
    ``solve_brackets(S, Y, F, count, cols, a, b, kind, phi_s, iters, P, K)`` is the census's bracketed
    Newton solve in s (``census._solve_in_s``) for ``kind`` 0 (phi = phi_s) or 1 (the wall residual
    r = 0), returning the zeros (n,) and the states there (n, 5);
    ``residual_extrema(S, Y, F, count, cols, a, b, P, K)`` the zeros of dr/ds in [a, b] by regula falsi
    (``census._bracketed_root``) and r there."""

    integrate: object
    restep: object
    rates: object
    residual: object
    G: object
    solve_brackets: object
    residual_extrema: object


@functools.lru_cache(maxsize=None)
def _bound(name: str, wall: str, limits: tuple) -> Compiled:
    _compile()
    if name not in CLOSURES:
        raise ValueError(f"closure {name!r} has no compiled form; known: {', '.join(CLOSURES)}")
    if wall not in WALLS:
        raise ValueError(f"wall {wall!r} has no compiled form; known: {', '.join(WALLS)}")
    cid, wid = CLOSURES.index(name), WALLS.index(wall)
    L = tuple(float(v) for v in limits)
    return Compiled(
        integrate=lambda s0, y0, f0, stops, s_end, rtol, atol, quadratures, max_steps, P, cap: _interruptible(
            _integrate, s0, y0, f0, stops, s_end, rtol, atol, quadratures, max_steps, P, cid, L, cap),
        restep=lambda s0, y0, f0, h, P: _interruptible(_restep, s0, y0, f0, h, P, cid, L),
        rates=lambda s, y, P: _interruptible(_rhs_points, s, y, P, cid, L),
        residual=lambda s, phi, Qh, P, K: _interruptible(_residual_points, s, phi, Qh, P, K, cid, wid, L),
        G=lambda phi, P: _interruptible(_G_points, phi, P, cid, L),
        solve_brackets=lambda S, Y, F, count, cols, a, b, kind, phi_s, iters, P, K: _interruptible(
            _solve_brackets, S, Y, F, count, cols, a, b, kind, phi_s, iters, P, K, cid, wid, L),
        residual_extrema=lambda S, Y, F, count, cols, a, b, P, K: _interruptible(
            _residual_extrema, S, Y, F, count, cols, a, b, P, K, cid, wid, L))


def compiled(closure, wall: str, limits) -> Compiled:
    """The compiled functions for the closure module ``closure`` and the wall ``wall`` (compiled, or
    loaded from :func:`cache_dir`, at the first call of a process; the bound set is kept, so a call per
    rate evaluation costs a dictionary look-up).  ``limits`` is (PHI_CLIP, PHI_DILUTE, MAX_STEP,
    MIN_STEP, Q_BLOWUP) of :mod:`bvp_chute.solve.topdown`, which owns them."""
    if not ENABLED:
        raise RuntimeError(f"compiled trajectories are not available: {why_not()}")
    return _bound(closure.NAME, wall, tuple(limits))


def _rhs(s, y, P, cid, L, out):
    """The top-down rates at (s, y) into ``out``: ``rhs_topdown`` of the generated code at one point,
    phi clipped where the coefficients are evaluated as :meth:`TopDown.rhs` does."""
    phi = min(max(y[0], -L[0]), L[0])
    nu, z = _nu_z(phi)
    chi, dchi = _chi1(cid, nu, z)
    c = _values_of(nu, z, P[_IR], P[_IMU], chi, dchi, P[_IB0], P[_IB1], P[_IB2])
    r = _rates_of(s, (phi, y[1], y[2], y[3], y[4]), P, nu, z, c)
    for i in range(5):
        out[i] = r[i]


def _nu_z(phi):
    """nu = nu_m expit(phi) and z = 1 - nu/nu_m = expit(-phi) from one exponential (of -|phi|, so that
    neither overflows)."""
    e = math.exp(-abs(phi))
    if phi >= 0.0:
        return _NU_M / (1.0 + e), e / (1.0 + e)
    return _NU_M * e / (1.0 + e), 1.0 / (1.0 + e)


def _rhs_points(s, y, P, cid, L):
    """_rhs at every row of y (n, 5), s (n,)."""
    n = s.shape[0]
    out = np.empty((n, 5))
    for k in range(n):
        _rhs(s[k], y[k], P, cid, L, out[k])
    return out


def _G_points(phi, P, cid, L):
    """G = nu F0 at every phi, clipped to [-L[0], L[0]] (TopDown.w)."""
    n = phi.shape[0]
    out = np.empty(n)
    for k in range(n):
        nu, z = _nu_z(min(max(phi[k], -L[0]), L[0]))
        chi, dchi = _chi1(cid, nu, z)
        out[k] = _values_of(nu, z, P[_IR], P[_IMU], chi, dchi, P[_IB0], P[_IB1], P[_IB2])[_IG]
    return out


def _residual_points(s, phi, Qh, P, K, cid, wid, L):
    """The wall residual r and dr/dphi at every point, phi clipped to [-L[0], L[0]] (TopDown.residual)."""
    n = s.shape[0]
    r = np.empty(n)
    d = np.empty(n)
    for k in range(n):
        ph = min(max(phi[k], -L[0]), L[0])
        nu, z = _nu_z(ph)
        chi, dchi, d2chi = _chi2(cid, nu, z)
        v = _values_of(nu, z, P[_IR], P[_IMU], chi, dchi, P[_IB0], P[_IB1], P[_IB2])
        c = _coefficients_of(nu, z, P[_IR], P[_IMU], dchi, d2chi, v, P[_IB0], P[_IB1], P[_IB2])
        r[k], d[k] = _residual_of(wid, s[k], ph, Qh[k], P, K, nu, z, c)
    return r, d


def _step(s, y, f, h, P, cid, L, K, ynew, tmp, last):
    """One DOP853 step: K[0] = f given; fills K[1:12], ynew and (if last) K[12] = rhs(s + h, ynew);
    ``tmp`` (5,) is scratch."""
    for i in range(5):
        K[0, i] = f[i]
    for st in range(1, _STAGES):
        for i in range(5):
            acc = 0.0
            for j in range(st):
                acc += _A[st, j] * K[j, i]
            tmp[i] = y[i] + acc * h
        _rhs(s + _C[st] * h, tmp, P, cid, L, K[st])
    for i in range(5):
        acc = 0.0
        for j in range(_STAGES):
            acc += _B[j] * K[j, i]
        ynew[i] = y[i] + h * acc
    if last:
        _rhs(s + h, ynew, P, cid, L, K[_STAGES])


def _finite(v):
    """Whether every entry of v is finite."""
    for x in v:
        if not math.isfinite(x):
            return False
    return True


def _one(s0, y0, f0, stops, s_end, rtol, atol, quadratures, max_steps, P, cid, L, S, Y, F, at_stop):
    """One trajectory (fly's loop for one column); returns (count, end, dilute_from, rejected, tries,
    overflow)."""
    cap = S.shape[0]
    n_stops = stops.shape[0]
    K = np.empty((_STAGES + 1, 5))
    ynew = np.empty(5)
    tmp = np.empty(5)
    y = y0.copy()
    f = f0.copy()
    s = s0
    if math.isnan(f[0]):            # the rates at the start not given: taken here (fly passes NaN)
        _rhs(s0, y, P, cid, L, f)
    h = max(1e-3, 1e-2 * abs(s0))
    active = _finite(y) and _finite(f) and s < s_end
    nxt = 0
    while nxt < n_stops and stops[nxt] <= s0:
        nxt += 1
    clipped = s0 if y[0] < L[1] else math.inf
    S[0] = s0
    for i in range(5):
        Y[0, i] = y[i]
        F[0, i] = f[i]
    count = 1
    overflow = False
    for q in range(n_stops):
        if stops[q] == s0:
            for i in range(5):
                at_stop[q, i] = y[i]
    tries = 0
    en_prev = 1.0
    was_rejected = False
    rejected = 0
    end = s_end if active else s0
    while active:
        target = stops[nxt] if nxt < n_stops else s_end
        target = min(target, s_end)
        hi = min(min(h, L[2]), target - s)
        land = hi >= target - s
        _step(s, y, f, hi, P, cid, L, K, ynew, tmp, True)
        dil = y[0] < L[1]
        en = 0.0
        en_bad = False
        for i in range(5):
            if i == 0:
                sc = atol[0]
                if dil or y[0] > L[0]:
                    sc = math.inf
            elif i == 1:
                sc = atol[1] + rtol * max(abs(y[1]), abs(ynew[1]))
            else:
                sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
                if dil or not quadratures:
                    sc = math.inf
            a5 = 0.0
            a3 = 0.0
            for j in range(_STAGES + 1):
                a5 += _E5[j] * K[j, i]
                a3 += _E3[j] * K[j, i]
            e5 = a5 / sc
            e3 = a3 / sc
            den = math.sqrt(e5 * e5 + 0.01 * e3 * e3)
            if den > 0:             # NaN compares False: no contribution, as np.where in fly
                v = abs(hi) * e5 * e5 / den
                if math.isnan(v):
                    en_bad = True
                elif v > en:
                    en = v
        if en_bad:
            en = math.nan
        fin_new = _finite(ynew)
        ok = math.isfinite(en) and en <= 1.0 and fin_new
        bad = (not math.isfinite(en)) or (not fin_new)
        e = max(en, 1e-10) if not math.isnan(en) else math.nan
        if ok:
            grow = 0.9 * e ** (-0.7 * _EXPONENT) * max(en_prev, 1e-4) ** (0.4 * _EXPONENT)
            cap_up = 1.0 if was_rejected else 5.0
            fac = min(max(grow, 0.2), cap_up)
            en_prev = e
        elif bad:
            fac = 0.1
        else:
            fac = min(max(0.9 * e ** -_EXPONENT, 0.2), 0.9)
        was_rejected = not ok
        if not ok:
            rejected += 1
        tries += 1
        h = max(hi * fac, h) if (land and ok) else hi * fac
        dead = h < L[3] * max(1.0, abs(s))
        if ok:
            s = target if land else s + hi
            for i in range(5):
                y[i] = ynew[i]
                f[i] = K[_STAGES, i]
            if y[0] < L[1] and not math.isfinite(clipped):
                clipped = s
            if count < cap:
                S[count] = s
                for i in range(5):
                    Y[count, i] = y[i]
                    F[count, i] = f[i]
            else:
                overflow = True
            count += 1
            if land and nxt < n_stops:
                for i in range(5):
                    at_stop[nxt, i] = y[i]
                nxt += 1
            if s >= s_end:
                active = False
            if math.exp(s) * abs(y[1]) > L[4]:
                active = False
                end = s
        if dead:
            active = False
            end = s
        if tries >= max_steps:
            active = False
            end = s
        if overflow:
            active = False
    return count, end, clipped, rejected, tries, overflow


def _integrate(s0, y0, f0, stops, s_end, rtol, atol, quadratures, max_steps, P, cid, L, cap):
    m = s0.shape[0]
    S = np.full((m, cap), np.nan)
    Y = np.full((m, cap, 5), np.nan)
    F = np.full((m, cap, 5), np.nan)
    at_stop = np.full((m, stops.shape[0], 5), np.nan)
    count = np.zeros(m, dtype=np.int64)
    end = np.empty(m)
    dil = np.empty(m)
    rejected = np.zeros(m, dtype=np.int64)
    tries = np.zeros(m, dtype=np.int64)
    over = np.zeros(m, dtype=np.bool_)
    for k in range(m):
        c, e, d, rj, tr, ov = _one(s0[k], y0[k], f0[k], stops, s_end, rtol, atol, quadratures, max_steps, P, cid, L,
                                  S[k], Y[k], F[k], at_stop[k])
        count[k], end[k], dil[k], rejected[k], tries[k], over[k] = c, e, d, rj, tr, ov
    return S, Y, F, count, end, dil, at_stop, rejected, tries, over


def _restep(s0, y0, f0, h, P, cid, L):
    n = s0.shape[0]
    out = np.empty((n, 5))
    K = np.empty((_STAGES + 1, 5))
    ynew = np.empty(5)
    tmp = np.empty(5)
    for k in range(n):
        _step(s0[k], y0[k], f0[k], h[k], P, cid, L, K, ynew, tmp, False)
        for i in range(5):
            out[k, i] = ynew[i]
    return out


def _sign(v):
    """np.sign for one float (NaN for NaN, so that a comparison with it is False)."""
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    if v == 0.0:
        return 0.0
    return math.nan


def _target(x, S, Y, F, n_c, c, kind, phi_s, P, KW, cid, wid, L, K, ynew, tmp, f):
    """(g, dg/ds) at s = x on trajectory column c: one step from the last node at or below x (as
    :func:`bvp_chute.solve.topdown.restep`), f = the rates there; kind 0: g = phi - phi_s, kind 1: g =
    the wall residual r (``census._residual_fn``).  ``ynew`` holds the state at x on return."""
    lo, hi = 0, n_c                       # the number of nodes <= x (the nodes ascend; the first n_c are valid)
    while lo < hi:
        mid = (lo + hi) // 2
        if S[mid, c] <= x:
            lo = mid + 1
        else:
            hi = mid
    k = min(max(lo - 1, 0), n_c - 1)
    if x == S[k, c]:                      # on a node: its state and rates (a step of 0 gives the same)
        for i in range(5):
            ynew[i] = Y[k, i, c]
            f[i] = F[k, i, c]
    else:
        y0 = np.empty(5)
        f0 = np.empty(5)
        for i in range(5):
            y0[i] = Y[k, i, c]
            f0[i] = F[k, i, c]
        _step(S[k, c], y0, f0, x - S[k, c], P, cid, L, K, ynew, tmp, False)
        _rhs(x, ynew, P, cid, L, f)
    if kind == 0:
        return ynew[0] - phi_s, f[0]
    ph = min(max(ynew[0], -L[0]), L[0])
    nu, z = _nu_z(ph)
    chi, dchi, d2chi = _chi2(cid, nu, z)
    v = _values_of(nu, z, P[_IR], P[_IMU], chi, dchi, P[_IB0], P[_IB1], P[_IB2])
    co = _coefficients_of(nu, z, P[_IR], P[_IMU], dchi, d2chi, v, P[_IB0], P[_IB1], P[_IB2])
    r, dr_dphi = _residual_of(wid, x, ph, ynew[1], P, KW, nu, z, co)
    return r, math.exp(x) * (ynew[1] + f[1]) + dr_dphi * f[0]


def _hermite_start(a, b, ga, gb, da, db):
    """Where the cubic Hermite interpolant of g on [a, b] (values ga, gb, slopes da, db) vanishes:
    the bracketed solves' first iterate (its error is O(h^4), the secant's O(h^2)).  Newton on the
    cubic kept in the bracket, 8 steps; the secant point where a slope is not finite, the midpoint
    where that leaves (a, b).  ``census._hermite_start`` is the same arithmetic, vectorised."""
    h = b - a
    x = a - ga * h / (gb - ga) if gb != ga else 0.5 * (a + b)
    if not (x > a and x < b):
        x = 0.5 * (a + b)
    m0 = h * da
    m1 = h * db
    if not (math.isfinite(m0) and math.isfinite(m1)):
        return x
    t = (x - a) / h
    lo = 0.0
    hi = 1.0
    for _ in range(8):
        t2 = t * t
        t3 = t2 * t
        p = (2.0 * t3 - 3.0 * t2 + 1.0) * ga + (t3 - 2.0 * t2 + t) * m0 + (3.0 * t2 - 2.0 * t3) * gb + (t3 - t2) * m1
        dp = (6.0 * t2 - 6.0 * t) * (ga - gb) + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (3.0 * t2 - 2.0 * t) * m1
        if _sign(p) == _sign(ga):
            lo = t
        else:
            hi = t
        tn = t - p / dp if dp != 0.0 else 0.5 * (lo + hi)
        if not (math.isfinite(tn) and tn > lo and tn < hi):
            tn = 0.5 * (lo + hi)
        t = tn
    x = a + t * h
    if not (x > a and x < b):
        x = 0.5 * (a + b)
    return x


def _solve_brackets(S, Y, F, count, cols, a0, b0, kind, phi_s, iters, P, KW, cid, wid, L):
    """``census._solve_in_s`` column by column: Newton kept in the bracket [a, b] (bisection where a
    step leaves it), the same arithmetic in the same order; returns (x (n,), states at x (n, 5))."""
    n = cols.shape[0]
    out = np.empty(n)
    states = np.empty((n, 5))
    K = np.empty((_STAGES + 1, 5))
    ynew = np.empty(5)
    tmp = np.empty(5)
    f = np.empty(5)
    for j in range(n):
        c = cols[j]
        n_c = count[c]
        a = a0[j]
        b = b0[j]
        ga, da = _target(a, S, Y, F, n_c, c, kind, phi_s, P, KW, cid, wid, L, K, ynew, tmp, f)
        gb, db = _target(b, S, Y, F, n_c, c, kind, phi_s, P, KW, cid, wid, L, K, ynew, tmp, f)
        x = _hermite_start(a, b, ga, gb, da, db)
        for _ in range(iters):
            gx, dg = _target(x, S, Y, F, n_c, c, kind, phi_s, P, KW, cid, wid, L, K, ynew, tmp, f)
            if _sign(gx) == _sign(ga):
                a = x
                ga = gx
            else:
                b = x
            new = x if gx == 0.0 else x - gx / dg
            if not math.isfinite(new) or new < a or new > b:
                new = 0.5 * (a + b)
            conv = abs(new - x) <= 1e-14 * max(1.0, abs(x)) or gx == 0.0 or b - a < 1e-14
            x = new
            if conv:
                break
        out[j] = x
        _target(x, S, Y, F, n_c, c, kind, phi_s, P, KW, cid, wid, L, K, ynew, tmp, f)
        for i in range(5):
            states[j, i] = ynew[i]
    return out, states


def _residual_extrema(S, Y, F, count, cols, a0, b0, P, KW, cid, wid, L):
    """``census._bracketed_root`` on dr/ds (the Illinois variant of regula falsi, tol 1e-13, 60
    iterations) column by column, each column stopping when its own bracket has closed; returns the
    extrema (n,) and r there (n,)."""
    n = cols.shape[0]
    out = np.empty(n)
    r_at = np.empty(n)
    K = np.empty((_STAGES + 1, 5))
    ynew = np.empty(5)
    tmp = np.empty(5)
    f = np.empty(5)
    for j in range(n):
        c = cols[j]
        n_c = count[c]
        a = a0[j]
        b = b0[j]
        _, fa = _target(a, S, Y, F, n_c, c, 1, 0.0, P, KW, cid, wid, L, K, ynew, tmp, f)
        _, fb = _target(b, S, Y, F, n_c, c, 1, 0.0, P, KW, cid, wid, L, K, ynew, tmp, f)
        side = 0
        x = 0.5 * (a + b)
        for _ in range(60):
            x = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
            if not (math.isfinite(x) and x > a and x < b):
                x = 0.5 * (a + b)
            _, fx = _target(x, S, Y, F, n_c, c, 1, 0.0, P, KW, cid, wid, L, K, ynew, tmp, f)
            left = _sign(fx) == _sign(fa)
            if left and side == 1:
                fb = 0.5 * fb
            if (not left) and side == -1:
                fa = 0.5 * fa
            if left:
                a = x
                fa = fx
            else:
                b = x
                fb = fx
            side = 1 if left else -1
            if b - a <= 1e-13 * max(1.0, abs(a)) or fx == 0.0:
                break
        out[j] = x
        r_at[j], _ = _target(x, S, Y, F, n_c, c, 1, 0.0, P, KW, cid, wid, L, K, ynew, tmp, f)
    return out, r_at


__all__ = ["ENABLED", "Compiled", "available", "cache_dir", "compiled", "why_not"]
