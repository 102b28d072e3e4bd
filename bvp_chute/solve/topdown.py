"""Trajectories from the free surface down: the generated top-down system, integrated many at once.

The top-down system (:mod:`symbolic.topdown`, generated into ``bvp_chute._generated.topdown``)
is the steady model in s = ln N, N the overburden, with states (phi, Qh, zeta, Uh, Vh); it does
not contain the holdup.  A trajectory is labelled by its top temperature w_top (the limit of
w N^-beta at the free surface, w itself there when the concentration-gradient flux is off).
This module integrates a batch of trajectories side by side (one NumPy call per stage for all
of them), each with its own step size, and keeps every accepted node so that any trajectory
can be evaluated again anywhere by one more step from its nearest node below ("re-stepping":
as accurate as the integration itself, unlike an interpolant).

The integrator is the explicit Runge-Kutta pair DOP853 (order 8) with per-trajectory step control
on the largest scaled error of the states it controls.  The
trajectories hit the same stopping points ``stops`` exactly (the holdups asked for), so the
residual there is a value of the trajectory, not of an interpolant.

Two limits are kept finite by evaluating the coefficients at phi clipped to [-PHI_CLIP,
PHI_CLIP] (nu/nu_m in [1e-100, 1 - 1e-100]): the dilute limit (a runaway-heated layer whose
nu falls below 1e-100) and the packed limit (a gap below 1e-100).  In both the core rates do
not depend on phi any more (derived in docs/derivation.md, "The census"), so the clip changes
them by less than 1e-60.  Where nu < NU_DILUTE (1e-20) the core's rates and the residual equal
their dilute limits to that order, so phi and the quadratures leave the step control there: a
trajectory records where (``dilute_from``), and a state found below that depth is not trusted
for its heights and velocities.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from .._generated import dop853 as DOP853
from .._generated import topdown as gen_td
from .._generated import wall_index
from ..model import NU_M, Scene
from . import jit
from .problem import Problem

#: phi is clipped to [-PHI_CLIP, PHI_CLIP] where the coefficients are evaluated (module docstring)
PHI_CLIP = 230.0
#: nu at the start of every trajectory: the free-surface series holds there to about this
START_NU = 1e-12
#: ... and a trajectory starts at least this far (in s = ln N) above the deepest point asked for
START_LEAD = 40.0
#: a trajectory whose |Q| = |K|/(N w) exceeds this (physical values are O(1): Q tends to a constant
#: even in a runaway-heated layer) is blowing up: the flux diverges at a finite depth.  It ends there,
#: and the census keeps the sign of its residual below.
Q_BLOWUP = 100.0
#: no step is longer than this in s = ln N (N changes by e per unit): where phi has left the step
#: control (the dilute limit) the error estimate of Qh alone could be fooled by a step across a
#: blow-up of the flux
MAX_STEP = 1.0
#: a trajectory whose step falls below this (times max(1, |s|)) ends there (``Flights.end``)
MIN_STEP = 1e-9
#: below this nu a trajectory is in the dilute limit (module docstring)
NU_DILUTE = 1e-20
PHI_DILUTE = math.log(NU_DILUTE / NU_M)
#: what the compiled trajectories take of the above (:func:`bvp_chute.solve.jit.compiled`)
LIMITS = (PHI_CLIP, PHI_DILUTE, MAX_STEP, MIN_STEP, Q_BLOWUP)

# The explicit Runge-Kutta pair DOP853 (Hairer, Norsett & Wanner, Solving ODEs I, §II.10): order 8,
# error estimated by its embedded 5th- and 3rd-order combinations; its tableau is SciPy's (the same
# numbers solve_ivp uses), generated into bvp_chute._generated.dop853 so that a census imports no SciPy.
_C, _A, _B = DOP853.C, DOP853.A, DOP853.B
_E3, _E5 = DOP853.E3, DOP853.E5
_STAGES = DOP853.N_STAGES
_EXPONENT = 1.0 / (DOP853.ERROR_ESTIMATOR_ORDER + 1)
N_STATES = 5


def _flat(v, shape=None) -> np.ndarray:
    """v as a contiguous 1-D float array (broadcast to ``shape`` first, where it is not that shape)."""
    v = np.asarray(v, dtype=float)
    if shape is not None and v.shape != shape:
        v = np.broadcast_to(v, shape)
    return np.ascontiguousarray(v).reshape(-1)


class TopDown:
    """The top-down system of one scene: parameters, closure, start and wall residual.

    Parameters
    ----------
    scene : Scene
        Its holdup or height is ignored: the system does not contain it.
    """

    def __init__(self, scene: Scene):
        self.scene = scene
        P = Problem.from_scene(scene.with_(holdup=1.0, height=None) if scene.holdup is None
                               else scene.with_(holdup=1.0))
        self.problem = P
        self.p, self.closure = P.p, P.closure
        #: the wall's constants, and as the compiled census takes them (padded to one length)
        self.k = P.k
        self.k_tuple = tuple(float(v) for v in P.k) + (0.0,) * (wall_index.K_MAX - len(P.k))
        self.cos_a, self.tan_a = P.cos_a, P.tan_a
        self.beta, self.q1, self.u1, self.w2 = (float(v) for v in gen_td.top_series(self.p, self.closure))
        #: the parameters as a tuple of floats (what the compiled trajectories take)
        self.p_tuple = tuple(float(v) for v in self.p)
        #: whether this scene's trajectories may run compiled (:mod:`bvp_chute.solve.jit`); False runs
        #: them in NumPy (the reference the compiled ones are tested against)
        self.compiled = True

    @property
    def fast(self):
        """The compiled functions (:class:`bvp_chute.solve.jit.Compiled`) where :attr:`compiled` and
        numba are available, else None (NumPy)."""
        return jit.compiled(self.closure, self.scene.wall, LIMITS) if self.compiled and jit.available() else None

    # -- the generated functions, with phi clipped where the coefficients are evaluated -----
    def rhs(self, s, y):
        """d/ds of the states y (5, ...) at s (module docstring for the clip); compiled where
        :attr:`compiled` (the same generated rates, :mod:`bvp_chute.solve.jit`)."""
        fast = self.fast
        if fast is not None and y.shape[0] == N_STATES:
            shape = np.broadcast(s, y[0]).shape
            ss = _flat(s, shape)
            yy = np.ascontiguousarray((y if y.shape[1:] == shape else np.broadcast_to(y, (N_STATES,) + shape))
                                      .reshape(N_STATES, -1).T, dtype=float)
            return fast.rates(ss, yy, self.p_tuple).T.reshape((N_STATES,) + shape)
        yc = y if np.all(np.abs(y[0]) <= PHI_CLIP) else np.concatenate(
            [np.clip(y[:1], -PHI_CLIP, PHI_CLIP), y[1:]])
        return gen_td.rhs_topdown(s, yc, self.p, self.closure)

    def jac(self, s, y):
        """d(dphi/ds, dQh/ds)/d(phi, Qh), (2, 2, m)."""
        yc = np.concatenate([np.clip(y[:1], -PHI_CLIP, PHI_CLIP), y[1:5]])
        return gen_td.jac_topdown(s, yc, self.p, self.closure)

    def rhs_sensitivity(self, s, y):
        """d/ds of the states and of their sensitivity d(phi, Qh)/d ln w_top (rows 5, 6): y is (7, m).

        The sensitivity obeys the variational equation d delta/ds = J delta with the generated
        Jacobian J of the core."""
        f = np.empty_like(y)
        f[:5] = self.rhs(s, y[:5])
        J = self.jac(s, y[:5])
        f[5] = J[0, 0] * y[5] + J[0, 1] * y[6]
        f[6] = J[1, 0] * y[5] + J[1, 1] * y[6]
        return f

    def residual(self, s, phi, Qh):
        """The wall residual r = N Qh - K_w/(N_w w): the wall's energy condition with its slip ((50)
        with (49) for the bumpy wall); and dr/dphi (compiled where :attr:`compiled`)."""
        fast = self.fast
        if fast is not None:
            shape = np.broadcast(s, phi, Qh).shape
            r, d = fast.residual(*(_flat(v, shape) for v in (s, phi, Qh)), self.p_tuple, self.k_tuple)
            return r.reshape(shape), d.reshape(shape)
        r, d = self.problem.wall.wall_residual(s, np.clip(phi, -PHI_CLIP, PHI_CLIP), Qh, self.p, self.k, self.closure)
        shape = np.broadcast(s, phi, Qh).shape        # a constant term (a wall's dr/dphi = 0) as an array
        return np.broadcast_to(np.asarray(r, dtype=float), shape), np.broadcast_to(np.asarray(d, dtype=float), shape)

    def w(self, s, phi):
        """w = (N/G(nu))^(1/2), (30) (G compiled where :attr:`compiled`)."""
        fast = self.fast
        if fast is not None:
            phi = np.asarray(phi, dtype=float)
            G = fast.G(_flat(phi), self.p_tuple).reshape(phi.shape)
        else:
            G = self.problem.coefficients(np.clip(phi, -PHI_CLIP, PHI_CLIP))[2]["G"]
        return np.sqrt(np.exp(s) / G)

    def slip(self, s, phi):
        """u_w of (49) at a wall state (s = ln N_w, phi)."""
        return self.problem.slip_phi(np.clip(phi, -PHI_CLIP, PHI_CLIP), self.w(s, phi))

    # -- the free-surface start ------------------------------------------------
    def start_s(self, w_top) -> np.ndarray:
        """ln of the overburden where each trajectory starts: nu = START_NU there (to leading order)."""
        F0_0 = float(self.problem.coefficients_nu(np.array([0.0]))["F0"][0])
        w_top = np.asarray(w_top, dtype=float)
        # nu ~ N/(F0 w^2) with w = w_top N^beta: solve N^(1 - 2 beta) = START_NU F0 w_top^2
        return (math.log(START_NU * F0_0) + 2.0 * np.log(w_top)) / (1.0 - 2.0 * self.beta)

    def start(self, w_top, s0) -> np.ndarray:
        """States (5, m) at s0 on the trajectories of ``w_top``: the free-surface series.

        w = w_top N^beta (1 + w2 N^2), nu from N = G(nu) w^2 (:meth:`Problem.phi_for_G`, Newton
        kept inside a bracket: G = nu F0 increases with nu), Qh = q1, U = u1 w_top N^(1+beta),
        V = int U dN; zeta = 0.  What the series leaves out is O(N^2) in w without the flux
        (a relabelling of the trajectory) and O(nu) in Q, which decays like N0/N below.
        """
        w_top = np.asarray(w_top, dtype=float)
        N = np.exp(np.asarray(s0, dtype=float))
        w = w_top * N**self.beta * (1.0 + self.w2 * N**2)
        # a target beyond that range starts at its end, deliberately: the census's packed-limit trajectory
        # (w_top = 1e-60, the census's W_COLD_LIMIT) lies beyond PHI_CLIP + 10 and starts in the clipped state
        phi = self.problem.phi_for_G(N / w**2, lo=-700.0, hi=PHI_CLIP + 10.0, outside="end")
        Uh = self.u1 * w_top * N**self.beta
        return np.array([phi, np.full_like(N, self.q1), np.zeros_like(N), Uh, Uh / (2.0 + self.beta)])

    def start_sensitivity(self, y0) -> np.ndarray:
        """d(phi, Qh)/d ln w_top at the start states y0: G(nu) = N/w^2 gives d phi = -2 G/(G' nu z) d ln w;
        Qh = q1 does not depend on w_top."""
        nu, z, c = self.problem.coefficients(np.clip(y0[0], -PHI_CLIP, PHI_CLIP))
        return np.array([-2.0 * c["G"] / (c["dG_dnu"] * nu * z), np.zeros_like(nu)])


@dataclass
class Flights:
    """A batch of trajectories and their accepted nodes.

    Attributes
    ----------
    w_top : ndarray (m,)
    s : ndarray (k, m)
        Accepted nodes of each trajectory (column), padded with NaN after its last one.
    y, f : ndarray (k, 5, m)
        States and their s-derivatives at the nodes.
    count : ndarray (m,) of int
        Nodes per trajectory.
    end : ndarray (m,)
        Where each trajectory ended: the requested end, or where its states stopped being finite.
    stops : ndarray (n,)
        The stopping points every trajectory lands on exactly; ``at_stop`` (n, 5, m) the states there
        (NaN if the trajectory ended before).
    dilute_from : ndarray (m,)
        The first node at which nu < NU_DILUTE (inf if none).
    steps, rejected, evaluations : int
        Accepted steps of the longest trajectory, rejections in all, rhs evaluations as batched calls
        (compiled: the stages of the trajectory that took most tries, what one batch would call).
    """

    w_top: np.ndarray
    s: np.ndarray
    y: np.ndarray
    f: np.ndarray
    count: np.ndarray
    end: np.ndarray
    stops: np.ndarray
    at_stop: np.ndarray
    dilute_from: np.ndarray
    steps: int
    rejected: int
    evaluations: int


#: which states the relative tolerance applies to: phi (a log) is controlled absolutely
_RELATIVE = np.array([0.0, 1.0, 1.0, 1.0, 1.0])[:, None]


def _scale(y, ynew, rtol, atol):
    rel = np.concatenate([_RELATIVE, np.zeros((y.shape[0] - N_STATES, 1))])
    return atol + rtol * rel * np.maximum(np.abs(y), np.abs(ynew))


#: absolute error per state, per unit of rtol (phi is a log of nu; N Qh is compared with R ~ 0.05-0.3
#: at the wall; the quadratures start at zero): where a state is far below rtol times these, its
#: relative error is not asked for
ATOL = (1.0, 1e-2, 1.0, 1.0, 1.0)


def fly(td: TopDown, w_top, s_end: float, stops=(), rtol: float = 1e-11, atol=None,
        s_start=None, max_steps: int = 20000, quadratures: bool = True, sensitivity: bool = False) -> Flights:
    """Integrate the trajectories of ``w_top`` from their free-surface start to ``s_end``.

    Parameters
    ----------
    td : TopDown
    w_top : array_like (m,)
    s_end : float
        ln N at which to stop (the deepest holdup of interest: ln(m cos(alpha))).
    stops : sequence of float
        Values of s every trajectory lands on exactly (sorted, within (start, s_end]).
    rtol, atol : float, tuple of 5 floats
        Error control per state: |error| <= atol + rtol |y| for each state of each trajectory (phi
        absolutely only); atol defaults to rtol times ``ATOL``.
    sensitivity : bool
        Also integrate d(phi, Qh)/d ln w_top (states 5 and 6; not step-controlled).
    quadratures : bool
        Whether zeta, U, V take part in the step control (they do not feed back: without them the
        core (phi, Q), and so the residual, is as accurate and the steps are longer).
    s_start : array_like, optional
        Where to start (default :meth:`TopDown.start_s`, at least ``START_LEAD`` above ``s_end``).
    max_steps : int
        Accepted plus rejected steps of any one trajectory at most (a guard, not a tolerance).

    Returns
    -------
    Flights
    """
    w_top = np.atleast_1d(np.asarray(w_top, dtype=float))
    m = w_top.size
    if s_start is None:
        # where nu = START_NU, but at least START_LEAD above the end: a hot trajectory, dilute at every
        # depth asked for, still starts above them all
        s0 = np.minimum(td.start_s(w_top), s_end - START_LEAD)
    else:
        s0 = np.minimum(np.broadcast_to(np.asarray(s_start, float), (m,)).copy(), s_end)
    stops = np.asarray(sorted(float(v) for v in stops if v <= s_end), dtype=float)
    marks = np.append(stops, s_end)          # where a step must land: each stop, then the end
    n = N_STATES + (2 if sensitivity else 0)
    atol = rtol * np.asarray(ATOL) if atol is None else np.asarray(atol, dtype=float)
    atol = np.concatenate([atol, np.full(n - N_STATES, np.inf)])[:, None]
    rhs = td.rhs_sensitivity if sensitivity else td.rhs
    with np.errstate(all="ignore"):
        y = td.start(w_top, s0)
        if sensitivity:
            y = np.concatenate([y, td.start_sensitivity(y)])
        if td.fast is not None and not sensitivity:
            # the compiled loop takes the rates at the start itself (NaN here: one compiled function
            # fewer to load in a process that needs no other rates)
            f = np.full_like(y, np.nan)
            return _fly_compiled(td, w_top, s0, y, f, stops, s_end, rtol, atol[:N_STATES, 0], quadratures, max_steps)
        f = rhs(s0, y)
    s = s0.copy()
    h = np.maximum(1e-3, 1e-2 * np.abs(s0))
    active = np.isfinite(y).all(axis=0) & np.isfinite(f).all(axis=0) & (s < s_end)
    nxt = np.searchsorted(stops, s0, side="right")             # index of the next stop of each
    at_stop = np.full((stops.size, n, m), np.nan)
    clipped = np.where(y[0] < PHI_DILUTE, s0, np.inf)
    cap = 256
    S = np.full((cap, m), np.nan)
    Y = np.full((cap, n, m), np.nan)
    F = np.full((cap, n, m), np.nan)
    S[0], Y[0], F[0] = s0, y, f
    count = np.ones(m, dtype=int)
    for k in np.nonzero(np.isin(s0, stops))[0]:
        at_stop[np.searchsorted(stops, s0[k]), :, k] = y[:, k]
    tries = np.zeros(m, dtype=int)
    en_prev = np.ones(m)                    # the last accepted step's error (PI control)
    was_rejected = np.zeros(m, dtype=bool)
    rejected = evals = 0
    end = np.where(active, s_end, s0)
    while active.any():
        idx = np.nonzero(active)[0]
        si, yi, fi = s[idx], y[:, idx], f[:, idx]
        target = np.minimum(marks[nxt[idx]], s_end)
        hi = np.minimum(np.minimum(h[idx], MAX_STEP), target - si)
        land = hi >= target - si
        with np.errstate(all="ignore"):
            ynew, K = _step(rhs, si, yi, fi, hi)
            evals += _STAGES
            sc = _scale(yi, ynew, rtol, atol)
            # in the dilute limit, and beyond the packed clip, only Qh matters (module docstring)
            dil = yi[0] < PHI_DILUTE
            sc[0] = np.where(dil | (yi[0] > PHI_CLIP), np.inf, sc[0])
            sc[2:N_STATES] = np.where(dil | (not quadratures), np.inf, sc[2:N_STATES])
            flat = K.reshape(K.shape[0], -1)
            e5 = (_E5 @ flat).reshape(sc.shape) / sc
            e3 = (_E3 @ flat).reshape(sc.shape) / sc
            den = np.sqrt(e5**2 + 0.01 * e3**2)
            en = np.max(np.where(den > 0, np.abs(hi) * e5**2 / np.where(den > 0, den, 1.0), 0.0), axis=0)
        ok = np.isfinite(en) & (en <= 1.0) & np.isfinite(ynew).all(axis=0)
        bad = ~np.isfinite(en) | ~np.isfinite(ynew).all(axis=0)
        # PI step control (Gustafsson 1991; Hairer & Wanner, Solving ODEs II, IV.2): the error's trend
        # along the trajectory enters through the previous accepted step's; no growth right after a
        # rejection
        e = np.maximum(en, 1e-10)
        grow = 0.9 * e ** (-0.7 * _EXPONENT) * np.maximum(en_prev[idx], 1e-4) ** (0.4 * _EXPONENT)
        cap_up = np.where(was_rejected[idx], 1.0, 5.0)
        fac = np.where(ok, np.clip(grow, 0.2, cap_up),
                       np.where(bad, 0.1, np.clip(0.9 * e ** -_EXPONENT, 0.2, 0.9)))
        en_prev[idx[ok]] = e[ok]
        was_rejected[idx] = ~ok
        acc = idx[ok]
        rej = idx[~ok]
        rejected += rej.size
        tries[idx] += 1
        h[idx] = np.where(land & ok, np.maximum(hi * fac, h[idx]), hi * fac)
        # a step that could not be taken even at a tiny size ends the trajectory there
        # a step size that has collapsed ends the trajectory: its states blow up at a finite depth
        # (a column that packs with K -> -infinity), or cannot be integrated at all
        dead = idx[(h[idx] < MIN_STEP * np.maximum(1.0, np.abs(si)))]
        if acc.size:
            a = ok
            s[acc] = np.where(land[a], target[a], si[a] + hi[a])
            y[:, acc] = ynew[:, a]
            f[:, acc] = K[_STAGES][:, a]
            newly = (y[0, acc] < PHI_DILUTE) & ~np.isfinite(clipped[acc])
            clipped[acc[newly]] = s[acc[newly]]
            if np.max(count[acc]) >= cap:
                S = np.concatenate([S, np.full((cap, m), np.nan)])
                Y = np.concatenate([Y, np.full((cap, n, m), np.nan)])
                F = np.concatenate([F, np.full((cap, n, m), np.nan)])
                cap *= 2
            S[count[acc], acc] = s[acc]
            Y[count[acc], :, acc] = y[:, acc].T
            F[count[acc], :, acc] = f[:, acc].T
            count[acc] += 1
            hit = acc[land[a] & (nxt[acc] < stops.size)]
            if hit.size:
                at_stop[nxt[hit], :, hit] = y[:, hit].T
                nxt[hit] += 1
            done = acc[s[acc] >= s_end]
            active[done] = False
            # |Q| = N |Qh| beyond Q_BLOWUP: the energy flux diverges at a finite depth (a column that packs
            # with K -> -infinity, or a dilute one whose production outruns its dissipation); it ends there
            blown = acc[np.exp(s[acc]) * np.abs(y[1, acc]) > Q_BLOWUP]
            active[blown] = False
            end[blown] = s[blown]
        if dead.size:
            active[dead] = False
            end[dead] = s[dead]
        over = idx[tries[idx] >= max_steps]
        active[over] = False
        end[over] = s[over]
    k = int(count.max())
    return Flights(w_top=w_top, s=S[:k], y=Y[:k], f=F[:k], count=count, end=end, stops=stops, at_stop=at_stop,
                   dilute_from=clipped, steps=int(count.max()) - 1, rejected=int(rejected), evaluations=evals)


def _fly_compiled(td, w_top, s0, y0, f0, stops, s_end, rtol, atol, quadratures, max_steps) -> Flights:
    """:func:`fly`'s loop compiled (:mod:`bvp_chute.solve.jit`), one trajectory after another; a
    trajectory with more nodes than the first allotment is integrated again with a larger one."""
    integrate = td.fast.integrate
    m = w_top.size
    P = td.p_tuple
    y0t, f0t = np.ascontiguousarray(y0.T), np.ascontiguousarray(f0.T)
    at = np.ascontiguousarray(atol, dtype=float)
    cap = 512
    out = integrate(s0, y0t, f0t, stops, float(s_end), float(rtol), at, bool(quadratures), int(max_steps), P, cap)
    S, Y, F, count, end, dil, at_stop, rejected, tries, over = out
    while over.any():
        cap *= 4
        redo = np.nonzero(over)[0]
        part = integrate(s0[redo], y0t[redo], f0t[redo], stops, float(s_end), float(rtol), at, bool(quadratures),
                         int(max_steps), P, cap)
        grown = [np.full((m, cap) + a.shape[2:], np.nan) for a in (S, Y, F)]
        for g, a, b in zip(grown, (S, Y, F), part[:3]):
            g[:, :a.shape[1]] = a
            g[redo] = b
        S, Y, F = grown
        for a, b in zip((count, end, dil, at_stop, rejected, tries, over), part[3:]):
            a[redo] = b
    k = int(count.max())
    return Flights(w_top=w_top, s=np.ascontiguousarray(S[:, :k].T), y=np.ascontiguousarray(Y[:, :k].transpose(1, 2, 0)),
                   f=np.ascontiguousarray(F[:, :k].transpose(1, 2, 0)), count=count.astype(int), end=end,
                   stops=stops, at_stop=np.ascontiguousarray(at_stop.transpose(1, 2, 0)), dilute_from=dil,
                   steps=k - 1, rejected=int(rejected.sum()), evaluations=int(tries.max()) * _STAGES if m else 0)


def restep(td: TopDown, fl: Flights, cols, s_at) -> np.ndarray:
    """States (5, n) of trajectories ``cols`` (n,) at ``s_at`` (n,): one Dormand-Prince step from the
    nearest accepted node at or below (its local error is the integration's, at most)."""
    cols = np.asarray(cols, dtype=int)
    s_at = np.asarray(s_at, dtype=float)
    Sg = fl.s[:, cols]
    k = np.sum(Sg <= s_at[None, :], axis=0) - 1
    k = np.clip(k, 0, fl.count[cols] - 1)
    s0 = Sg[k, np.arange(cols.size)]
    n = fl.y.shape[1]
    y0 = fl.y[k, :, cols].T if cols.size else np.zeros((n, 0))
    f0 = fl.f[k, :, cols].T if cols.size else np.zeros((n, 0))
    h = s_at - s0
    if td.fast is not None and n == N_STATES and cols.size:
        return np.ascontiguousarray(td.fast.restep(np.ascontiguousarray(s0, dtype=float), np.ascontiguousarray(y0.T),
                                         np.ascontiguousarray(f0.T), np.ascontiguousarray(h, dtype=float),
                                         td.p_tuple).T)
    with np.errstate(all="ignore"):
        y, _ = _step(td.rhs_sensitivity if n > N_STATES else td.rhs, s0, y0, f0, h, last=False)
    return y


def _step(rhs, s, y, f, h, last=True):
    """One DOP853 step of sizes h (m,) from (s, y, f = rhs(s, y)): (y_new, stages (13, 5, m)); the
    last stage is rhs(s + h, y_new) (for the error estimate and the next step), omitted if not ``last``."""
    K = np.empty((_STAGES + 1,) + y.shape)
    K[0] = f
    flat = K.reshape(_STAGES + 1, -1)
    for i in range(1, _STAGES):
        dy = (_A[i, :i] @ flat[:i]).reshape(y.shape) * h
        K[i] = rhs(s + _C[i] * h, y + dy)
    y_new = y + h * (_B @ flat[:_STAGES]).reshape(y.shape)
    if last:
        K[_STAGES] = rhs(s + h, y_new)
    return y_new, K


__all__ = ["Flights", "NU_DILUTE", "PHI_CLIP", "Q_BLOWUP", "START_NU", "TopDown", "fly", "restep"]
