"""Every steady state of a scene, by shooting from the free surface: the census.

In the overburden N the model holds no holdup (:mod:`bvp_chute.solve.topdown`): one family of
trajectories from the free surface, labelled by the top temperature w_top, carries the steady
states of every holdup.  The state of holdup m sits where a trajectory meets the wall
conditions (49), (50) at N = m cos(alpha): a zero of the wall residual r(s; w_top) at
s = ln(m cos alpha).  So

* **at one holdup** (:func:`census` with ``holdup=m``): r(s_m; w) on a log grid of w_top, every
  sign change a state.  Between grid values where r turns without changing sign (a near-tangent
  pair) the grid is refined until the pair shows or the minimum is clearly away from zero; where a
  trajectory that reaches the wall neighbours one that blew up above it, the edge is refined too.
  Each zero is then refined by CLUSTER Chebyshev points in ln w_top at the tight tolerance
  (:func:`_refine`), its numbers interpolated to it;
* **over a range of holdups** (``holdup=(lo, hi)``): along every trajectory the zeros of r in s
  are the states it carries (a near-tangent pair inside one step included); the zero curves in the
  (holdup, w_top) plane join them, folds in holdup are where a curve turns back in s, and the grid
  is refined in w_top wherever the number of zeros changes between neighbours or a curve leaves
  through the edge of a blow-up;
* **at a height** (``height=H``): the range census first, then the states with H(surface_nu) = H
  along each curve.

The range of w_top is not fixed: it is extended until the asymptotics of both ends say that no
zero can follow (:func:`_end_certified`, :func:`_range_ends`).  As w_top -> infinity the column is dilute everywhere and r tends
to the dilute-limit residual r_inf(s), a function of s alone; as w_top -> 0 it is packed to the
gap and r tends to the packed-limit residual r_0(s).  Beyond the grid's ends a zero is possible
only where the limit residual is within the observed distance |r - r_limit| of zero; at every
other holdup the end is a certificate ("no zero for w_top above w_hi").  Where a limit residual
vanishes, a branch of states runs to w_top -> 0 or infinity at that holdup: an asymptote, said so.

Every state is then classified from its own profile (flowing / near_packed / plug / nonphysical /
static, the thresholds of :mod:`bvp_chute.solve.admissibility` and :mod:`bvp_chute.solve.attempt`) and, if
asked, polished by collocation (solve_bvp from the census profile); census and collocation must
agree to ``AGREE_RTOL`` in slip, surface velocity and H(1e-2), or the state is flagged.

Nothing here depends on a clock: the grid, its refinements and its extensions are decided by
the numbers alone.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..model import NU_M, Scene
from .admissibility import CLASSES as _ADMISSIBILITY_CLASSES
from .admissibility import (JAM_GAP, NEAR_PACKED_GAPS, PLUG_HOLDUP_SHARE, PLUG_VELOCITY_SHARE, jamming_fraction,
                            SLIP_FREE, sheared_class)
from .attempt import FROZEN_W, run, to_solution
from .options import SolverOptions
from .problem import Problem
from .solution import DENSE_NU, SURFACE_NUS, ByNu, FlowScalars, Solution
from .topdown import Q_BLOWUP, TopDown, fly, restep

#: Census and collocation must agree to this (relative) in slip, surface velocity and H(1e-2).
AGREE_RTOL = 1e-8
#: The status of a solve whose census found no steady state at all (the certificate says why).
NO_STATE = "no_state"
#: The classes of a census state: those of the admissibility module, and "static" (a frozen column:
#: w below FROZEN_W at the mass median or at the surface, what attempt.frozen calls a static bed),
#: in order of preference when a case has several states.
CLASSES = (*_ADMISSIBILITY_CLASSES, "static")


@dataclass(frozen=True)
class CensusOptions:
    """Options of :func:`census`.

    Attributes
    ----------
    w_lo, w_hi : float
        The first grid of top temperatures, [w_lo, w_hi] (extended by the asymptotic checks).
    per_decade : int
        Grid points per decade of w_top.
    rtol_scan : float
        Integration tolerance of the grid (locating states and counting them).
    rtol : float
        Integration tolerance of the refinement and of the states' numbers.
    w_min, w_max : float
        The extension never goes beyond these; if the asymptotics are not reached there, the
        result says so (``ends``).
    resolution : float
        In ln w_top: count changes between neighbours are located to this, and a pair of zeros
        closer than this in ln w_top is below the census's resolution (said in the result).
    polish : bool
        Polish every state at the requested holdup by collocation and compare.
    """

    w_lo: float = 1e-2
    w_hi: float = 1e2
    per_decade: int = 24
    rtol_scan: float = 1e-8
    rtol: float = 1e-11
    w_min: float = 1e-8
    w_max: float = 1e10
    resolution: float = 1e-6
    polish: bool = True

    def __post_init__(self):
        for name in ("w_lo", "w_hi", "w_min", "w_max", "rtol_scan", "rtol", "resolution"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is not valid; allowed: a number > 0")
        if not self.w_min <= self.w_lo < self.w_hi <= self.w_max:
            raise ValueError(f"w_lo = {self.w_lo!r}, w_hi = {self.w_hi!r} are not valid; allowed: "
                             f"w_min = {self.w_min:g} <= w_lo < w_hi <= w_max = {self.w_max:g}")
        if not (isinstance(self.per_decade, int) and 4 <= self.per_decade <= 1000):
            raise ValueError(f"per_decade = {self.per_decade!r} is not valid; allowed: an integer in [4, 1000]")


@dataclass(frozen=True)
class CensusState(FlowScalars):
    """One steady state the census found: the numbers of :class:`FlowScalars`, from the census's own
    trajectory (the holdup m = N_w/cos(alpha)), and what the census adds.

    Attributes
    ----------
    w_top : float
        The trajectory's label: w at the free surface (w N^-beta with the concentration-gradient flux).
    verdict : str
        One of CLASSES, from the census profile.
    reasons : tuple of str
    near_packed_shares : dict
        {gap: share of the holdup where 1 - nu/nu_m < gap} for the gaps of
        :data:`bvp_chute.solve.admissibility.NEAR_PACKED_GAPS`, from the census profile.
    residual_slope : float
        d r/d ln w_top at the state (0 at a fold in holdup).
    solution : Solution or None
        The collocation polish (``CensusOptions.polish``): its own class and numbers.
    agreement : float
        Largest relative difference of slip, surface velocity and H(1e-2) between census and
        collocation (NaN without a polish).
    flag : str
        Empty, or why the state is not confirmed (no polish, the polish failed, or disagreed).  A
        static state is confirmed when collocation converges to a static bed too (status
        ``static_bed``, which has no numbers to compare: ``agreement`` stays NaN).
    """

    w_top: float
    verdict: str
    reasons: tuple
    near_packed_shares: dict = field(default_factory=dict, compare=False)
    residual_slope: float = math.nan
    solution: Solution | None = field(default=None, repr=False, compare=False)
    agreement: float = math.nan
    flag: str = ""

    @property
    def flowing(self) -> bool:
        return self.verdict == "flowing"

    @property
    def confirmed_static(self) -> bool:
        """A static column whose collocation polish collapsed to a static bed too (status
        ``static_bed``): a state of its own, with the census's numbers only."""
        return self.verdict == "static" and self.solution is not None and self.solution.status == "static_bed"

    def summary(self) -> dict:
        """JSON-ready scalars (the ``--json`` ``states`` entries)."""
        def f(v):
            return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)
        return {"holdup": f(self.holdup), "w_top": f(self.w_top), "slip_velocity": f(self.slip_velocity),
                "surface_velocity": f(self.surface_velocity), "flow_rate": f(self.flow_rate),
                "height": f(self.height[1e-2]), "heights": {f"{k:g}": f(v) for k, v in self.height.items()},
                "mean_nu": {f"{k:g}": f(v) for k, v in self.mean_nu.items()}, "max_nu": f(self.max_nu),
                "wall_nu": f(self.wall_nu), "wall_w": f(self.wall_w), "class": self.verdict,
                "near_packed_shares": {f"{k:g}": f(v) for k, v in self.near_packed_shares.items()},
                "reasons": list(self.reasons), "regime": self.regime, "residual_slope": f(self.residual_slope),
                "agreement": f(self.agreement), "flag": self.flag,
                "polished": None if self.solution is None else self.solution.verdict}


@dataclass(frozen=True)
class Fold:
    """A fold in holdup: where a zero curve turns back (holdup extremal along it)."""

    holdup: float
    w_top: float
    accuracy: float          # estimated error of ``holdup``
    kind: str                # "max" or "min" (the curve exists below / above this holdup nearby)


@dataclass(frozen=True)
class End:
    """What the asymptotics say at one end of the w_top range.

    ``side`` is "hot" (w_top -> infinity, the dilute limit) or "cold" (w_top -> 0, the packed
    limit); ``w`` the grid's end there; ``certified`` whether, at every requested holdup, no zero
    lies beyond it; ``asymptotes`` the holdups where the limit residual vanishes (a branch of
    states runs to that end there); ``note`` the statement in words.
    """

    side: str
    w: float
    certified: bool
    asymptotes: tuple
    note: str


@dataclass(frozen=True)
class Census:
    """The result of :func:`census`.

    Attributes
    ----------
    scene : Scene
    holdups : tuple
        The requested holdup (one number), range (lo, hi), or, for a height, the range searched.
    height : float or None
        The requested height (with ``surface_nu``), if any.
    states : tuple of CensusState
        The states at the requested holdup or height, sorted by max nu (densest last).
    curve : dict of ndarray
        Every zero-curve point found in the range: holdup, w_top, slip_velocity, surface_velocity,
        height (H(1e-2)), max_nu, wall_nu, class; empty for a single holdup.
    folds : tuple of Fold
    ends : tuple of End
        The hot and cold ends of the w_top range.
    w_range : (float, float)
    trajectories : int
        Trajectories integrated in all.
    certificate : str
        What was shown, in words (the verdict's basis).
    resolution : float
    """

    scene: Scene
    holdups: tuple
    height: float | None
    surface_nu: float
    states: tuple
    curve: dict
    folds: tuple
    ends: tuple
    w_range: tuple
    trajectories: int
    certificate: str
    resolution: float

    @property
    def flowing(self) -> tuple:
        """The flowing states (confirmed or not)."""
        return tuple(st for st in self.states if st.flowing)


# ---------------------------------------------------------------------------------------------
# the residual on a grid
# ---------------------------------------------------------------------------------------------
def _grid(lo, hi, per_decade):
    n = max(3, int(math.ceil(per_decade * math.log10(hi / lo))) + 1)
    return np.geomspace(lo, hi, n)



def _stop_residual(td: TopDown, fl, k, s_k):
    """r at stop ``k`` (s = s_k) of every trajectory of ``fl``; for one that blew up above it
    (:data:`~bvp_chute.solve.topdown.Q_BLOWUP`) +-inf with the sign of its residual where it ended,
    NaN for one that ended there for another reason."""
    y = fl.at_stop[k]
    with np.errstate(all="ignore"):
        r = np.asarray(td.residual(s_k, y[0], y[1])[0], dtype=float)
    short = ~np.isfinite(r)
    if short.any():
        cols = np.nonzero(short)[0]
        last = fl.y[fl.count[cols] - 1, :, cols].T
        s_last = fl.s[fl.count[cols] - 1, cols]
        with np.errstate(all="ignore"):
            r_last = np.asarray(td.residual(s_last, last[0], last[1])[0], dtype=float)
        blown = (fl.end[cols] < s_k) & (np.exp(s_last) * np.abs(last[1]) > Q_BLOWUP)
        r[cols[blown]] = np.copysign(np.inf, r_last[blown])
    return r


def _residual_along(td: TopDown, fl, col, s_values):
    """r at depths ``s_values`` on trajectory ``col`` of ``fl``, by re-stepping; beyond the trajectory's
    end, +-inf if it blew up (with its residual's sign there), NaN otherwise."""
    s_values = np.asarray(s_values, dtype=float)
    out = np.full(s_values.size, np.nan)
    reach = s_values <= fl.end[col]
    if reach.any():
        y = restep(td, fl, np.full(int(reach.sum()), col), s_values[reach])
        with np.errstate(all="ignore"):
            out[reach] = td.residual(s_values[reach], y[0], y[1])[0]
    if (~reach).any():
        k = fl.count[col] - 1
        last, s_last = fl.y[k, :, col], fl.s[k, col]
        if math.exp(s_last) * abs(last[1]) > Q_BLOWUP:
            with np.errstate(all="ignore"):
                r_last = float(td.residual(s_last, last[0], last[1])[0])
            out[~reach] = math.copysign(math.inf, r_last)
    return out


def _residual_at(td: TopDown, w, s_m, rtol, s_start=None):
    """r(s_m; w) for the trajectories of ``w`` (see :func:`_stop_residual`)."""
    fl = fly(td, w, s_m, stops=[s_m], rtol=rtol, quadratures=False, s_start=s_start)
    return _stop_residual(td, fl, 0, s_m), fl


def _brackets(lw, r):
    """Index pairs (i, i+1) of neighbours with opposite signs of r (finite), and local minima of |r|
    between equal signs: candidates for a close pair."""
    ok = ~np.isnan(r)
    sg = np.sign(r)
    idx = np.nonzero(ok[:-1] & ok[1:] & (sg[:-1] * sg[1:] < 0))[0]
    exact = np.nonzero(ok & (r == 0))[0]
    dips = []
    for i in range(1, r.size - 1):
        if np.isfinite(r[i - 1:i + 2]).all() and sg[i - 1] == sg[i] == sg[i + 1] and abs(r[i]) < abs(r[i - 1]) \
                and abs(r[i]) <= abs(r[i + 1]):
            dips.append(i)
    return list(idx), list(exact), dips


def _dip_crosses(lw3, r3):
    """Does the parabola through three points (a local minimum of |r|) reach zero, or come close
    enough (within its own curvature's reach over the interval) to need a finer look?"""
    a, b, c = lw3
    ra, rb, rc = r3
    denom = (a - b) * (a - c) * (b - c)
    if denom == 0:
        return True
    A = (c * (rb - ra) + b * (ra - rc) + a * (rc - rb)) / denom
    B = (c * c * (ra - rb) + b * b * (rc - ra) + a * a * (rb - rc)) / denom
    Cc = ra - A * a * a - B * a
    if A == 0:
        return False
    xv = -B / (2 * A)
    rv = Cc - B * B / (4 * A)
    # the vertex value has the sign of rb unless the parabola crosses zero; look closer when the
    # vertex is within a quarter of the middle value's size of zero (the parabola is only a model)
    return (np.sign(rv) != np.sign(rb)) or abs(rv) < 0.25 * abs(rb) and a < xv < c


#: a fold within this relative distance of the range's ends is the curve leaving the range (seen at 1e-7 to 2e-6): dropped
FOLD_EDGE = 1e-4
#: the edge of a blow-up is looked at this many times, EDGE_POINTS trajectories each time
EDGE_LEVELS, EDGE_POINTS = 5, 15
#: points per bracket in the refinement: Chebyshev-Lobatto nodes in ln w_top
CLUSTER = 12
#: refinement passes at most (each narrows a bracket to about 1/CLUSTER of itself if the
#: interpolant is not yet consistent)
REFINE_PASSES = 6
#: numbers interpolated to the root (the others, the class and the profile, are the nearest member's)
NUMBER_FIELDS = ("slip_velocity", "surface_velocity", "flow_rate", "wall_nu", "wall_w", "max_nu")


def _lobatto(a, b, k=CLUSTER):
    return 0.5 * (a + b) - 0.5 * (b - a) * np.cos(np.pi * np.arange(k) / (k - 1))


def _cheb_fit(x, y, a, b, deg):
    t = (2 * x - (a + b)) / (b - a)
    return np.polynomial.chebyshev.Chebyshev.fit(t, y, deg, domain=[-1, 1])


def _cheb_values(x, Y, a, b, deg, at):
    """The least-squares Chebyshev series of degree ``deg`` through (x, Y[:, j]) on [a, b] (as
    :func:`_cheb_fit`, for every column j of Y at once: one least-squares solve), each evaluated at
    ``at`` (in x); returns (k,) for Y (n, k).  The columns' coefficients equal separate fits' to
    round-off (the same scaled Vandermonde matrix as numpy's ``chebfit``)."""
    C = np.polynomial.chebyshev
    t = (2 * x - (a + b)) / (b - a)
    V = C.chebvander(t, deg)
    scl = np.sqrt(np.square(V).sum(axis=0))
    scl[scl == 0] = 1.0
    coef = np.linalg.lstsq(V / scl, Y, rcond=t.size * np.finfo(float).eps)[0] / scl[:, None]
    return C.chebval((2 * at - (a + b)) / (b - a), coef)


def _refine(td, s_m, brackets, opt, nus=SURFACE_NUS):
    """The zeros of r(s_m; ln w) in ``brackets`` [(a, b)], each with its state's numbers.

    Each pass integrates CLUSTER Chebyshev-Lobatto points of every open bracket at ``opt.rtol``
    with the quadratures (one batch).  In a bracket, every sign change between neighbouring
    points is a zero; the Chebyshev interpolant of r through all the points gives it, and is
    accepted when the interpolant of degree CLUSTER - 3 (least squares) puts it within 1e-11 in
    ln w_top: then the numbers of the state are interpolated there the same way.  Otherwise
    the next pass takes the sign change's neighbours as the bracket.

    Returns a list of (ln w_top, numbers dict, residual slope, error estimate, Flights, member
    index nearest to the zero, converged).
    """
    todo = [(float(a), float(b)) for a, b in brackets]
    out = []
    for _pass in range(REFINE_PASSES):
        if not todo:
            break
        pts = np.concatenate([_lobatto(a, b) for a, b in todo])
        w = np.exp(pts)
        s0 = np.minimum(td.start_s(w), s_m - 26.0)     # the polish needs N_w e^-25 above the wall
        fl = fly(td, w, s_m, stops=[s_m], rtol=opt.rtol, s_start=s0)
        r_all = _stop_residual(td, fl, 0, s_m)
        nxt = []
        for q, (a, b) in enumerate(todo):
            cols = np.arange(q * CLUSTER, (q + 1) * CLUSTER)
            x, r = pts[cols], r_all[cols]
            if not np.all(np.isfinite(r)):
                # members that blew up (r infinite) or ended: narrow to the sign changes between the
                # members that did not, and between a finite member and a blown-up one
                ok = ~np.isnan(r)
                sg = np.nonzero(ok[:-1] & ok[1:] & (np.sign(r[:-1]) * np.sign(r[1:]) <= 0))[0]
                nxt += [(x[i], x[i + 1]) for i in sg if x[i + 1] - x[i] > 1e-13]
                continue
            sg = np.nonzero(np.sign(r[:-1]) * np.sign(r[1:]) <= 0)[0]
            fit = _cheb_fit(x, r, a, b, CLUSTER - 1)
            low = _cheb_fit(x, r, a, b, CLUSTER - 3)
            for i in sg:
                lo_, hi_ = x[i], x[i + 1]
                root = _poly_root(fit, a, b, lo_, hi_)
                root_low = _poly_root(low, a, b, lo_, hi_)
                if root is None or root_low is None or abs(root - root_low) > 1e-11 * max(1.0, abs(root)):
                    if _pass == REFINE_PASSES - 1 or hi_ - lo_ < 1e-13:
                        out.append(_member_state(td, fl, cols, x, r, a, b, s_m, nus, root if root is not None
                                                 else 0.5 * (lo_ + hi_), converged=False, fit=fit))
                    else:
                        nxt.append((lo_, hi_))
                    continue
                out.append(_member_state(td, fl, cols, x, r, a, b, s_m, nus, root, converged=True, fit=fit))
        todo = nxt
    return out


def _poly_root(fit, a, b, lo, hi):
    """The root of the Chebyshev series ``fit`` (on [a, b] mapped to [-1, 1]) in [lo, hi], or None."""
    roots = fit.roots()
    real = roots[np.abs(roots.imag) < 1e-9].real
    x = 0.5 * (a + b) + 0.5 * (b - a) * real
    x = x[(x >= lo - 1e-14) & (x <= hi + 1e-14)]
    return float(x[0]) if x.size == 1 else None


def _member_state(td, fl, cols, x, r, a, b, s_m, nus, root, converged, fit=None):
    """The state at the zero ``root``: its numbers interpolated over the bracket's members, class and
    profile from the member nearest to it (:func:`_interpolated_state`); the interpolation's error
    estimate (against the interpolant two degrees lower) and the residual's slope there (``fit``: the
    interpolant of r over the members, if the caller has it)."""
    members = _numbers(td, fl, cols, np.full(cols.size, s_m), np.exp(x), nus)
    st = _interpolated_state(members, x, a, b, root, CLUSTER - 1)
    t = (2 * root - (a + b)) / (b - a)
    err = 0.0
    keys = ("slip_velocity", "surface_velocity", "flow_rate", "height")     # max_nu is a node maximum
    vs = [np.array([mm[key][1e-2] if key == "height" else mm[key] for mm in members], dtype=float) for key in keys]
    fin = [k for k, v in enumerate(vs) if np.all(np.isfinite(v))]
    if fin:
        low = _cheb_values(x, np.column_stack([vs[k] for k in fin]), a, b, CLUSTER - 3, root)
        for k, lo_v in zip(fin, low):
            hi_v = st[keys[k]][1e-2] if keys[k] == "height" else st[keys[k]]
            err = max(err, abs(hi_v - float(lo_v)) / max(abs(hi_v), 1e-300))
    fit = _cheb_fit(x, r, a, b, CLUSTER - 1) if fit is None else fit
    slope = float(fit.deriv()(t) * 2 / (b - a))
    near = int(np.argmin(np.abs(x - root)))
    return root, st, slope, err, fl, int(cols[near]), converged


# ---------------------------------------------------------------------------------------------
# the asymptotic ends
# ---------------------------------------------------------------------------------------------
#: labels far beyond any state: trajectories in the exact dilute (hot) and packed (cold) limits
W_HOT_LIMIT, W_COLD_LIMIT = 1e60, 1e-60
#: the limit trajectories start this far (in s) above the shallowest point asked for: started with
#: the free-surface Qh in the clipped state, the other solution of the Qh equation (~1/N) has
#: decayed by e^-40 there (docs/derivation.md, "The census")
LIMIT_LEAD = 40.0


def _end_certified(r_tail, r_lim):
    """Whether no zero can lie beyond the grid's end, from the residuals ``r_tail`` over the last
    decade of the grid (ordered toward the end) and the limit residual ``r_lim`` there.

    In the asymptotic regime r approaches its limit monotonically.  The end is certified when r
    has the sign of the limit and either is already within half the limit's distance from zero
    of it (|r - r_lim| < |r_lim|/2: it cannot reach zero and come back), or grows in size toward
    the end over the whole last decade with |r_lim| beyond it (the limit is infinite or larger:
    the linear grouping of B makes R -> -infinity at packing), or the whole last decade blows up above
    the wall with the sign of a limit that blows up too (no trajectory there reaches the wall)."""
    r_tail = np.asarray(r_tail, dtype=float)
    r_end = r_tail[-1]
    if np.isnan(r_lim) or np.isnan(r_tail).any() or np.sign(r_end) != np.sign(r_lim) or r_end == 0:
        return False
    if math.isinf(r_end):
        # the trajectories there blow up above the wall, as the limit does: none of them reaches it
        return bool(np.all(np.sign(r_tail) == np.sign(r_end)) and math.isinf(r_lim))
    if not np.all(np.isfinite(r_tail)):
        return False
    if abs(r_end - r_lim) < 0.5 * abs(r_lim):
        return True
    same = np.all(np.sign(r_tail) == np.sign(r_end))
    growing = np.all(np.diff(np.abs(r_tail)) > 0)
    return bool(same and growing and abs(r_lim) >= abs(r_end))


# ---------------------------------------------------------------------------------------------
# the states: numbers from the trajectory, class, polish
# ---------------------------------------------------------------------------------------------
def _solve_in_s(td, fl, cols, a, b, target, iters=40):
    """s in [a, b] with g(s) = 0 on trajectories ``cols`` (a bracketed sign change), ``target`` None
    for the wall residual (g = r, :func:`_residual_fn`) or a float phi_s (g = phi - phi_s): Newton on
    the re-stepped states kept in the bracket (bisection when a step leaves it); vectorised over the
    columns.  Returns (s (n,), the states there (5, n)).  Compiled where the trajectories are
    (``Compiled.solve_brackets``, the same arithmetic column by column)."""
    cols = np.asarray(cols, dtype=int)
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    fast = td.fast
    if fast is not None and fl.y.shape[1] == 5 and cols.size:
        x, y = fast.solve_brackets(fl.s, fl.y, fl.f, np.ascontiguousarray(fl.count, dtype=np.int64),
                                   np.ascontiguousarray(cols, dtype=np.int64), a, b,
                                   0 if target is not None else 1, float(target if target is not None else 0.0),
                                   int(iters), td.p_tuple, td.k_tuple)
        return x, np.ascontiguousarray(y.T)
    fn = _residual_fn(td) if target is None else _phi_target(target)

    def g(x):
        y = restep(td, fl, cols, x)
        with np.errstate(all="ignore"):
            return fn(x, y, td.rhs(x, y[:5]))

    ga, da = g(a)
    gb, db = g(b)
    x = _hermite_start(a, b, ga, gb, da, db)
    done = np.zeros(cols.size, dtype=bool)
    for _ in range(iters):
        gx, dg = g(x)
        left = np.sign(gx) == np.sign(ga)
        a, ga = np.where(left, x, a), np.where(left, gx, ga)
        b = np.where(left, b, x)
        with np.errstate(all="ignore"):
            new = np.where(gx == 0, x, x - gx / dg)          # an exact zero is kept, not bisected away
        bad = ~np.isfinite(new) | (new < a) | (new > b)
        new = np.where(bad, 0.5 * (a + b), new)
        conv = (np.abs(new - x) <= 1e-14 * np.maximum(1.0, np.abs(x))) | (gx == 0) | (b - a < 1e-14)
        x = np.where(done, x, new)
        done |= conv
        if done.all():
            break
    return x, restep(td, fl, cols, x)


def _hermite_start(a, b, ga, gb, da, db):
    """The first iterate of :func:`_solve_in_s`: where the cubic Hermite interpolant of g on [a, b]
    vanishes (error O(h^4) where the secant's is O(h^2)), by Newton on the cubic kept in the bracket;
    the secant point where a slope is not finite.  ``jit._hermite_start`` column by column."""
    h = b - a
    with np.errstate(all="ignore"):
        x = np.where(gb != ga, a - ga * h / (gb - ga), 0.5 * (a + b))
        x = np.where((x > a) & (x < b), x, 0.5 * (a + b))
        m0, m1 = h * da, h * db
        t = (x - a) / h
        lo, hi = np.zeros_like(t), np.ones_like(t)
        for _ in range(8):
            t2 = t * t
            t3 = t2 * t
            p = ((2.0 * t3 - 3.0 * t2 + 1.0) * ga + (t3 - 2.0 * t2 + t) * m0 + (3.0 * t2 - 2.0 * t3) * gb
                 + (t3 - t2) * m1)
            dp = (6.0 * t2 - 6.0 * t) * (ga - gb) + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (3.0 * t2 - 2.0 * t) * m1
            same = np.sign(p) == np.sign(ga)
            lo, hi = np.where(same, t, lo), np.where(same, hi, t)
            tn = np.where(dp != 0.0, t - p / dp, 0.5 * (lo + hi))
            t = np.where(np.isfinite(tn) & (tn > lo) & (tn < hi), tn, 0.5 * (lo + hi))
        xh = a + t * h
        xh = np.where((xh > a) & (xh < b), xh, 0.5 * (a + b))
    return np.where(np.isfinite(m0) & np.isfinite(m1), xh, x)


def _phi_target(phi_s):
    return lambda s_, y_, f_: (y_[0] - phi_s, f_[0])


def _residual_fn(td):
    def fn(s_, y_, f_):
        r, dr_dphi = td.residual(s_, y_[0], y_[1])
        N = np.exp(s_)
        return r, N * (y_[1] + f_[1]) + dr_dphi * f_[0]
    return fn


def _crossings(td: TopDown, fl, cols, nus=SURFACE_NUS):
    """Where each trajectory ``cols`` first reaches nu = nu_s going down from the surface, for every
    nu_s of ``nus``: (s_c, zeta_c), each (len(nus), n); NaN where it never does."""
    cols = np.asarray(cols, dtype=int)
    out_s = np.full((len(nus), cols.size), np.nan)
    out_z = np.full_like(out_s, np.nan)
    if not cols.size:
        return out_s, out_z
    phi = fl.y[:, 0, cols]                       # (K, n), NaN-padded
    S = fl.s[:, cols]
    for q, nu_s in enumerate(nus):
        phi_s = math.log(nu_s / (NU_M - nu_s))
        above = phi >= phi_s
        has = above.any(axis=0) & (phi[0] < phi_s)
        k = np.argmax(above, axis=0)
        sel = np.nonzero(has & (k > 0))[0]
        if not sel.size:
            continue
        a = S[k[sel] - 1, sel]
        b = S[k[sel], sel]
        c, y_c = _solve_in_s(td, fl, cols[sel], a, b, phi_s)
        out_s[q, sel] = c
        out_z[q, sel] = y_c[2]
    return out_s, out_z


def _part_below(x, level):
    """The part of each node interval (K - 1, n) where x < level, x taken linear in the interval: 1 or 0
    where both ends lie on one side, the fraction up to the crossing where they do not (so that a share
    does not depend on where the nodes happen to fall, as a midpoint rule's does by up to a step)."""
    a, b = x[:-1], x[1:]
    with np.errstate(all="ignore"):
        frac = np.where(a < level, (level - a) / (b - a), (b - level) / (b - a))
    both, neither = (a < level) & (b < level), (a >= level) & (b >= level)
    return np.where(both, 1.0, np.where(neither | ~np.isfinite(frac), 0.0, np.clip(frac, 0.0, 1.0)))


def _numbers(td: TopDown, fl, cols, s_w, w_top, nus=SURFACE_NUS) -> list:
    """The numbers and class of the states carried by trajectories ``cols`` with their walls at
    ``s_w`` (ln N_w), from the trajectories' nodes down to the wall; one dict per state.

    Shares of the class are sums over the node intervals (trapezoid in N, an interval that crosses the
    level counted up to the crossing, :func:`_part_below`): holdup share int_jammed dN / N_w, velocity
    share int_jammed dU / U_w (U_w = u(top) - u(wall)).
    """
    cols = np.asarray(cols, dtype=int)
    s_w = np.asarray(s_w, dtype=float)
    w_top = np.asarray(w_top, dtype=float)
    if not cols.size:
        return []
    cos_a = td.cos_a
    cross_s, cross_z = _crossings(td, fl, cols, nus)
    y_w = restep(td, fl, cols, s_w)[:5]
    Nw = np.exp(s_w)
    with np.errstate(all="ignore"):
        slip = np.asarray(td.slip(s_w, y_w[0]), dtype=float)
        w_w = np.asarray(td.w(s_w, y_w[0]), dtype=float)
    U_w = Nw * y_w[3]
    u_top = slip + U_w
    flow = (u_top * Nw - Nw**2 * y_w[4]) / cos_a
    # the nodes above each wall, the wall appended (nodes below it replaced by the wall)
    S = fl.s[:, cols].copy()
    Y = fl.y[:, :5, cols].copy()
    below = ~(S < s_w[None, :])
    S = np.where(below, s_w[None, :], S)
    Y = np.where(below[:, None, :], y_w[None, :, :], Y)
    S = np.concatenate([S, s_w[None, :]])
    Y = np.concatenate([Y, y_w[None]])
    N = np.exp(S)
    with np.errstate(all="ignore"):
        nu = NU_M / (1.0 + np.exp(-np.clip(Y[:, 0], -700, 700)))
        z = 1.0 / (1.0 + np.exp(np.clip(Y[:, 0], -700, 700)))
        w = td.w(S, Y[:, 0])
    U = N * Y[:, 3]
    dN, dU = np.diff(N, axis=0), np.diff(U, axis=0)
    nuJ = jamming_fraction(td.scene.mu)
    with np.errstate(all="ignore"):
        jam, fjam = _part_below(z, JAM_GAP), _part_below(-nu, -nuJ)
        hs = np.nansum(jam * dN, axis=0) / Nw
        vs = np.nansum(jam * dU, axis=0) / U_w
        fhs = np.nansum(fjam * dN, axis=0) / Nw
        fvs = np.nansum(fjam * dU, axis=0) / U_w
        near = {g: np.nansum(_part_below(z, g) * dN, axis=0) / Nw for g in NEAR_PACKED_GAPS}
    max_nu = np.nanmax(nu, axis=0)
    w_med = _interp_columns(0.5 * Nw, N, w)
    N_surf = Nw * math.exp(-25.0)
    w_surf = _interp_columns(N_surf, N, w)
    with np.errstate(all="ignore"):
        crossed = np.isfinite(cross_s) & (cross_s < s_w[None, :])
        H_all = np.where(crossed, y_w[2][None, :] - cross_z, np.nan)
        mean_all = np.where(crossed & (H_all > 0), (Nw[None, :] - np.exp(cross_s)) / cos_a / H_all, np.nan)
    H_all, mean_all = H_all.tolist(), mean_all.tolist()
    dil_above = (fl.dilute_from[cols] <= s_w).tolist()
    slip_fixed = td.problem.slip_determined
    out = []
    for i in range(cols.size):
        heights = {nu_s: H_all[q][i] for q, nu_s in enumerate(nus)}
        means = {nu_s: mean_all[q][i] for q, nu_s in enumerate(nus)}
        w_med_i, w_surf_i = float(w_med[i]), float(w_surf[i])
        reasons = []
        if dil_above[i]:
            reasons.append("the column is in the dilute limit (nu < 1e-20) above its wall: a runaway-heated "
                           "layer, not a flow")
        if slip_fixed and not slip[i] > 0:
            reasons.append(f"slip velocity u_w = {slip[i]:.4g} <= 0: the wall's shear work S_w u_w is not positive, "
                           "so a stationary wall would drive the material up the slope")
        if reasons:
            verdict = "nonphysical"
        elif w_med_i < FROZEN_W or w_surf_i < FROZEN_W:
            verdict = "static"
            reasons.append(f"a frozen column: w = {w_med_i:.3g} at the mass median and {w_surf_i:.3g} at the surface "
                           f"(below {FROZEN_W:g})")
        else:
            if hs[i] >= PLUG_HOLDUP_SHARE and math.isfinite(vs[i]) and vs[i] < PLUG_VELOCITY_SHARE:
                reasons.append(f"a jammed region (packing gap 1 - nu/nu_m < {JAM_GAP:g}) holds {hs[i]:.0%} of the "
                               f"holdup but carries {vs[i]:.1%} of the velocity increase u(top) - u(wall)")
            if fhs[i] >= PLUG_HOLDUP_SHARE and math.isfinite(fvs[i]) and fvs[i] < PLUG_VELOCITY_SHARE:
                reasons.append(f"the region above the jamming fraction nu_J(mu = {td.scene.mu:g}) = {nuJ:.3f} holds "
                               f"{fhs[i]:.0%} of the holdup but carries {fvs[i]:.1%} of the velocity increase")
            verdict, reasons = sheared_class(reasons, {g: float(v[i]) for g, v in near.items()})
        if not slip_fixed:
            reasons = list(reasons) + [SLIP_FREE.format(wall=td.scene.wall)]
        out.append(dict(holdup=float(Nw[i] / cos_a), w_top=float(w_top[i]), slip_velocity=float(slip[i]),
                        surface_velocity=float(u_top[i]), flow_rate=float(flow[i]),
                        wall_nu=float(nu[-1, i]), wall_w=float(w_w[i]), max_nu=float(max_nu[i]),
                        height=ByNu(heights), mean_nu=ByNu(means), verdict=verdict, reasons=tuple(reasons),
                        near_packed_shares={g: float(v[i]) for g, v in near.items()},
                        regime="dense" if max_nu[i] >= DENSE_NU else "dilute"))
    return out


def _interp_columns(t, X, V):
    """np.interp(t[i], X[:, i], V[:, i]) for every column i at once, X ascending down each column
    (held at the ends as np.interp holds them); a column with a non-finite entry by np.interp on its
    finite entries, as before."""
    K, n = X.shape
    ok = np.isfinite(X) & np.isfinite(V)
    k = np.clip(np.sum(X <= t[None, :], axis=0) - 1, 0, K - 2)
    j = np.arange(n)
    x0, x1, v0, v1 = X[k, j], X[k + 1, j], V[k, j], V[k + 1, j]
    with np.errstate(all="ignore"):
        out = np.where(x1 > x0, v0 + (t - x0) * (v1 - v0) / (x1 - x0), v1)
    out = np.where(t <= X[0], V[0], np.where(t >= X[-1], V[-1], out))
    for i in np.nonzero(~ok.all(axis=0))[0]:
        out[i] = np.interp(t[i], X[ok[:, i], i], V[ok[:, i], i])
    return out


def _polish_split(tol, n, solver):
    """Parts to split each census interval in for the polish's first mesh.  The census's steps
    (DOP853, order 8, at rtol 1e-11) and collocation's nodes (order 4 at ``tol``) both follow the
    profile's local scale, so their spacings keep a ratio: on figure 9's state the mesh solve_bvp ends
    with at tol 1e-8 has 14 nodes per census interval (1,081 for 77), twice that within one unit of
    x of the wall.  Starting at 12 (scaled as tol^(-1/4); 24 near the wall) it solves in 1 mesh
    iteration instead of 5.  Only the cost depends on this: the answer
    is solve_bvp's at ``tol``.  Capped so the first mesh keeps within half of ``max_nodes``."""
    k = int(math.ceil(12.0 * (1e-8 / tol) ** 0.25))
    return max(1, min(k, (min(solver.max_nodes, solver.start_max_nodes) // 2) // max(n - 1, 1)))


def _polish(scene: Scene, st: dict, td: TopDown, fl, j, solver: SolverOptions):
    """Collocation from the census profile of one state: (Solution, agreement)."""
    P = Problem.from_scene(scene.with_(holdup=st["holdup"], height=None))
    sw = math.log(P.N0)
    # the mesh: the census's own nodes over [0, x_top], each interval split in POLISH_SPLIT(tol) equal
    # parts (their spacing follows the profile's scales), at least solver.initial_nodes of them
    S = fl.s[:fl.count[j], j]
    S = np.unique(np.concatenate([[sw - solver.x_top], S[(S > sw - solver.x_top) & (S < sw)], [sw]]))
    k = _polish_split(solver.tol, S.size, solver)
    # within one unit of x of the wall (the dense layer) twice as many: there collocation needs
    # about 2k (on figure 9's state it doubles the nodes in x < 1 and no others)
    parts = np.where(sw - S[1:] < 1.0, 2 * k, k)
    starts = np.repeat(S[:-1], parts)
    offs = np.arange(parts.sum()) - np.repeat(np.cumsum(parts) - parts, parts)
    fine = starts + np.repeat(np.diff(S), parts) * offs / np.repeat(parts, parts)
    extra = np.linspace(sw - solver.x_top, sw, max(2, solver.initial_nodes - fine.size))
    s_at = np.unique(np.concatenate([fine, extra, [sw]]))[::-1]
    x = sw - s_at
    ys = restep(td, fl, np.full(s_at.size, j), s_at)
    phi, Qh, zeta, Uh = ys[0], ys[1], ys[2], ys[3]
    N = np.exp(s_at)
    w = td.w(s_at, phi)
    u = st["slip_velocity"] + (N[0] * Uh[0] - N * Uh)
    y = np.vstack([zeta[0] - zeta, u, phi, N * Qh * w])
    opt = replace(solver, formulation="overburden")
    att = run(P, x, y, opt)
    sol = to_solution(P, att, opt, f"census w_top={st['w_top']:.10g}", [("census", att.status, att.message)])
    if sol.state is None:
        return sol, math.nan
    a = sol.state
    diffs = [abs(a.slip_velocity - st["slip_velocity"]) / max(abs(st["slip_velocity"]), 1e-300),
             abs(a.surface_velocity - st["surface_velocity"]) / max(abs(st["surface_velocity"]), 1e-300),
             abs(a.height[1e-2] - st["height"][1e-2]) / max(abs(st["height"][1e-2]), 1e-300)]
    return sol, float(np.nanmax(diffs)) if np.isfinite(diffs).any() else math.nan


def _finish(scene, found, td, opt, solver):
    """CensusStates from the refined zeros: the polish by collocation and the comparison."""
    states = []
    for root, st, slope, err, fl, col, conv in found:
        sol, agree, flag = None, math.nan, ""
        if not conv:
            flag = f"the refinement in w_top did not converge in {REFINE_PASSES} passes"
        elif err > 0.1 * AGREE_RTOL:
            flag = f"the census's numbers are interpolated with an estimated error of {err:.1e}"
        if opt.polish:
            sol, agree = _polish(scene, st, td, fl, col, solver)
            if st["verdict"] == "static" and sol.status == "static_bed":
                pass                    # confirmed as static: a static bed has no numbers to compare
            elif sol.state is None:
                flag = flag or f"the collocation polish did not converge ({sol.status}: {sol.message})"
            elif not agree <= AGREE_RTOL:
                flag = flag or f"census and collocation differ by {agree:.1e} (more than {AGREE_RTOL:g})"
        else:
            flag = flag or "not polished"
        states.append(CensusState(residual_slope=slope, solution=sol, agreement=agree, flag=flag, **st))
    return tuple(sorted(states, key=lambda c: c.max_nu))


# ---------------------------------------------------------------------------------------------
# the census
# ---------------------------------------------------------------------------------------------
def census(scene: Scene, holdup=None, height=None, surface_nu: float = 1e-2, options: CensusOptions | None = None,
           solver: SolverOptions | None = None) -> Census:
    """Every steady state of ``scene`` at a holdup, over a range of holdups, or at a height.

    Parameters
    ----------
    scene : Scene
        Its own holdup or height is used when neither ``holdup`` nor ``height`` is given.
    holdup : float or (float, float), optional
        One holdup m, or a range (lo, hi).
    height : float, optional
        H(surface_nu) to find the states of.
    surface_nu : float
        The nu that defines the height (SURFACE_NUS holds the reported ones).
    options : CensusOptions, optional
    solver : SolverOptions, optional
        For the collocation polish.

    Returns
    -------
    Census
    """
    opt = options or CensusOptions()
    solver = solver or SolverOptions()
    if holdup is None and height is None:
        holdup, height = scene.holdup, scene.height
        surface_nu = scene.surface_nu if scene.height is not None else surface_nu
    if (holdup is None) == (height is None):
        raise ValueError(f"holdup = {holdup!r}, height = {height!r}: give exactly one")
    if height is not None:
        H = float(height)
        if not (math.isfinite(H) and H > 0):
            raise ValueError(f"height = {height!r} is not valid; allowed: height > 0")
        if not (math.isfinite(surface_nu) and 0 < surface_nu < NU_M):
            raise ValueError(f"surface_nu = {surface_nu!r} is not valid; allowed: 0 < surface_nu < {NU_M}")
        return _wall_refuses(scene, (math.nan, math.nan), H, float(surface_nu), opt) or \
            _census_height(scene, H, float(surface_nu), opt, solver)
    if isinstance(holdup, (tuple, list)):
        lo, hi = (float(v) for v in holdup)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise ValueError(f"holdup = {holdup!r} is not valid; allowed: (lo, hi) with 0 < lo < hi")
        return _wall_refuses(scene, (lo, hi), None, 1e-2, opt) or _census_range(scene, lo, hi, opt, solver)
    m = float(holdup)
    if not (math.isfinite(m) and m > 0):
        raise ValueError(f"holdup = {holdup!r} is not valid; allowed: holdup > 0")
    return _wall_refuses(scene, (m,), None, 1e-2, opt) or _census_at(scene, m, opt, solver)


def _wall_refuses(scene, holdups, height, surface_nu, opt):
    """A Census with no state, where the scene's wall cannot hold any steady state (its requirement,
    ``Problem.wall_requirement``: a wall without shear, a sliding wall off its one incline); None
    where it can.  No trajectory is needed: the momentum balance at the wall fails at every holdup."""
    why = Problem.from_scene(scene.with_(holdup=1.0, height=None)).wall_requirement
    if not why:
        return None
    empty = {k: np.array([]) for k in CURVE_COLUMNS}
    return Census(scene=scene, holdups=holdups, height=height, surface_nu=surface_nu, states=(),
                  curve=empty if len(holdups) == 2 else {}, folds=(), ends=(), w_range=(math.nan, math.nan),
                  trajectories=0, certificate=f"no steady state for any holdup on the {scene.wall} wall: {why}",
                  resolution=opt.resolution)


def _census_at(scene, m, opt, solver):
    td = TopDown(scene)
    s_m = math.log(m * td.cos_a)
    lo, hi = opt.w_lo, opt.w_hi
    w = _grid(lo, hi, opt.per_decade)
    # the grid and the two limit trajectories in one batch
    s0 = np.concatenate([td.start_s(w), np.full(2, s_m - LIMIT_LEAD)])
    r_all, _ = _residual_at(td, np.concatenate([w, [W_HOT_LIMIT, W_COLD_LIMIT]]), s_m, opt.rtol_scan, s0)
    r, r_hot, r_cold = r_all[:-2], r_all[-2:-1], r_all[-1:]
    trajectories = w.size + 2
    # extend until both ends are certified or the caps are reached
    tail = max(3, opt.per_decade + 1)
    while True:
        hot_ok = _end_certified(r[-tail:], float(r_hot[0]))
        cold_ok = _end_certified(r[:tail][::-1], float(r_cold[0]))
        grow_hi = not hot_ok and w[-1] < opt.w_max
        grow_lo = not cold_ok and w[0] > opt.w_min
        if not (grow_hi or grow_lo):
            break
        add = []
        if grow_hi:
            add.append(_grid(w[-1], min(w[-1] * 100.0, opt.w_max), opt.per_decade)[1:])
        if grow_lo:
            add.append(_grid(max(w[0] / 100.0, opt.w_min), w[0], opt.per_decade)[:-1])
        wn = np.concatenate(add)
        rn, _ = _residual_at(td, wn, s_m, opt.rtol_scan)
        trajectories += wn.size
        order = np.argsort(np.concatenate([w, wn]))
        w, r = np.concatenate([w, wn])[order], np.concatenate([r, rn])[order]
    ends = (_end("hot", w[-1], r[-1], float(r_hot[0]), hot_ok, m, opt.w_max),
            _end("cold", w[0], r[0], float(r_cold[0]), cold_ok, m, opt.w_min))
    # close pairs: refine around local minima of |r| until they cross or clearly do not
    lw = np.log(w)
    for _ in range(30):
        _, _, dips = _brackets(lw, r)
        look = [i for i in dips if lw[i + 1] - lw[i - 1] > opt.resolution and _dip_crosses(lw[i - 1:i + 2], r[i - 1:i + 2])]
        if not look:
            break
        # 8 points between the neighbours, none at the minimum itself (a near-duplicate of it would
        # hide the minimum from the next look)
        new = np.concatenate([np.linspace(lw[i - 1], lw[i + 1], 10)[1:-1] for i in look])
        new = new[np.min(np.abs(new[:, None] - lw[None, :]), axis=1) > 1e-12]
        rn, _ = _residual_at(td, np.exp(new), s_m, opt.rtol_scan)
        trajectories += new.size
        order = np.argsort(np.concatenate([lw, new]))
        lw, r = np.concatenate([lw, new])[order], np.concatenate([r, rn])[order]
    # the edges of a blow-up: where a trajectory that reaches the wall neighbours one that blew up
    # above it, r tends to -+infinity toward the edge and a pair of zeros can sit between the two
    # (a state whose trajectory only just reaches the wall): look closer, EDGE_POINTS at a time,
    # toward the edge, until a sign change shows or the interval is below the resolution
    for _ in range(EDGE_LEVELS):
        fin = np.isfinite(r)
        edges = [i for i in range(lw.size - 1) if fin[i] != fin[i + 1] and not np.isnan(r[i:i + 2]).any()
                 and lw[i + 1] - lw[i] > opt.resolution
                 and np.sign(r[i]) == np.sign(r[i + 1])]
        if not edges:
            break
        new = np.concatenate([np.linspace(lw[i], lw[i + 1], EDGE_POINTS + 2)[1:-1] for i in edges])
        rn, _ = _residual_at(td, np.exp(new), s_m, opt.rtol_scan)
        trajectories += new.size
        order = np.argsort(np.concatenate([lw, new]))
        lw, r = np.concatenate([lw, new])[order], np.concatenate([r, rn])[order]
    idx, exact, dips = _brackets(lw, r)
    brackets = [(lw[i], lw[i + 1]) for i in idx] + [(lw[i] - 1e-6, lw[i] + 1e-6) for i in exact]
    found = _refine(td, s_m, brackets, opt)
    trajectories += CLUSTER * len(brackets)
    states = _finish(scene, found, td, opt, solver)
    unresolved = [i for i in dips if _dip_crosses(lw[i - 1:i + 2], r[i - 1:i + 2])]
    cert = _certificate_at(m, states, w, r, ends, trajectories, unresolved, opt)
    return Census(scene=scene, holdups=(m,), height=None, surface_nu=1e-2, states=states, curve={}, folds=(),
                  ends=ends, w_range=(float(w[0]), float(w[-1])), trajectories=trajectories, certificate=cert,
                  resolution=opt.resolution)


def _end(side, w_end, r_end, r_lim, ok, m, cap):
    limit = "dilute" if side == "hot" else "packed"
    beyond = "above" if side == "hot" else "below"
    if ok and math.isinf(r_end):
        note = (f"no zero for w_top {beyond} {w_end:.3g}: the trajectories there blow up above the wall "
                f"(the flux diverges), as the {limit} limit does")
    elif ok:
        note = (f"no zero for w_top {beyond} {w_end:.3g}: r = {r_end:.3g} there, on its way to the {limit}-limit "
                f"residual {r_lim:.3g} of the same sign")
    else:
        note = (f"not certified: at w_top = {w_end:.3g} (cap {cap:g}) r = {r_end:.3g} and the {limit}-limit "
                f"residual is {r_lim:.3g}; states may lie {beyond}")
    return End(side=side, w=float(w_end), certified=bool(ok), asymptotes=(), note=note)


def _certificate_at(m, states, w, r, ends, trajectories, unresolved, opt):
    fin = r[np.isfinite(r)]
    smallest = float(np.min(np.abs(fin))) if fin.size else math.nan
    head = (f"{len(states)} zero(s) of the wall residual at holdup {m:g} for w_top in [{w[0]:.3g}, {w[-1]:.3g}] "
            f"({trajectories} trajectories; smallest |r| on the grid {smallest:.2g})")
    tail = "; ".join(e.note for e in ends)
    if unresolved:
        tail += f"; {len(unresolved)} local minimum of |r| not resolved to {opt.resolution:g} in ln w_top"
    return head + "; " + tail


__all__ = ["AGREE_RTOL", "CLASSES", "NO_STATE", "Census", "CensusOptions", "CensusState", "End", "Fold", "census"]


# ---------------------------------------------------------------------------------------------
# over a range of holdups: the zero curves
# ---------------------------------------------------------------------------------------------
def _node_residuals(td, fl, cols):
    """r and dr/ds at every node of trajectories ``cols``: (K, n) each (NaN beyond a trajectory's end)."""
    S = fl.s[:, cols]
    Y = fl.y[:, :, cols]
    Fd = fl.f[:, :, cols]
    with np.errstate(all="ignore"):
        r, dr_dphi = td.residual(S, Y[:, 0], Y[:, 1])
        N = np.exp(S)
        drds = N * (Y[:, 1] + Fd[:, 1]) + dr_dphi * Fd[:, 0]
    return np.asarray(r, dtype=float), np.asarray(drds, dtype=float)


def _zeros_along(td, fl, cols, s_lo, s_hi):
    """The zeros of r(s) along each trajectory of ``cols`` within [s_lo, s_hi]: (column, s) arrays.

    Every sign change of r between two nodes is one.  Where r keeps its sign at both ends of a step
    but its slope changes sign toward zero inside, the step may hold a near-tangent pair: the
    extremum of r inside the step is found on the re-stepped trajectory (the zero of dr/ds by
    :func:`_bracketed_root`, to 1e-13 of the step) and, if r changes sign there, the step is split
    at it into two brackets (a pair between two nodes is not lost)."""
    cols = np.asarray(cols, dtype=int)
    r, drds = _node_residuals(td, fl, cols)
    S = fl.s[:, cols]
    # every node interval of every trajectory at once (entries past a trajectory's end are NaN)
    valid = np.arange(S.shape[0])[:, None] < fl.count[cols][None, :]
    ra, rb, da, db = r[:-1], r[1:], drds[:-1], drds[1:]
    with np.errstate(invalid="ignore"):
        step = (valid[1:] & (S[1:] >= s_lo) & (S[:-1] <= s_hi) & np.isfinite(ra) & np.isfinite(rb)
                & (ra != 0.0))
        crosses = step & (np.sign(ra) != np.sign(rb))
        # r keeps its sign at both ends but its slope turns toward zero inside: a candidate pair
        dips = (step & ~crosses & np.isfinite(da) & np.isfinite(db) & (da * db < 0)
                & (np.sign(da) == -np.sign(ra)))
    i, k = np.nonzero(crosses.T)                 # trajectory by trajectory, down each one
    A, B, C = list(S[k, i]), list(S[k + 1, i]), list(cols[i])
    i, k = np.nonzero(dips.T)
    if i.size:
        cc, lo, hi, sg = cols[i], S[k, i], S[k + 1, i], np.sign(ra[k, i])
        fast = td.fast
        if fast is not None and fl.y.shape[1] == 5:
            xm, r_m = fast.residual_extrema(fl.s, fl.y, fl.f, np.ascontiguousarray(fl.count, dtype=np.int64),
                                            np.ascontiguousarray(cc, dtype=np.int64), lo, hi, td.p_tuple,
                                            td.k_tuple)
        else:
            fn = _residual_fn(td)

            def g(x):                                # (r, dr/ds)
                y = restep(td, fl, cc, x)
                with np.errstate(all="ignore"):
                    return fn(x, y, td.rhs(x, y[:5]))

            xm = _bracketed_root(lambda x: g(x)[1], lo, hi)
            r_m = g(xm)[0]
        crossed = sg * r_m < 0
        for k in np.nonzero(crossed)[0]:
            A += [lo[k], xm[k]]
            B += [xm[k], hi[k]]
            C += [cc[k], cc[k]]
    if not C:
        return np.array([], dtype=int), np.array([])
    Cc = np.array(C, dtype=int)
    z, _ = _solve_in_s(td, fl, Cc, np.array(A), np.array(B), None)
    keep = (z >= s_lo) & (z <= s_hi)
    return Cc[keep], z[keep]


def _bracketed_root(h, a, b, tol=1e-13, iters=60):
    """x in [a, b] with h(x) = 0, h changing sign on [a, b]: the Illinois variant of regula falsi,
    vectorised (superlinear; the bracket is kept, so it cannot leave [a, b])."""
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    fa, fb = h(a), h(b)
    side = np.zeros(a.shape, dtype=int)
    x = 0.5 * (a + b)
    for _ in range(iters):
        with np.errstate(all="ignore"):
            x = np.where(fb != fa, (a * fb - b * fa) / (fb - fa), 0.5 * (a + b))
        x = np.where(np.isfinite(x) & (x > a) & (x < b), x, 0.5 * (a + b))
        fx = h(x)
        left = np.sign(fx) == np.sign(fa)
        # Illinois: halve the kept end's value when the same end is kept twice running
        fb = np.where(left & (side == 1), 0.5 * fb, fb)
        fa = np.where(~left & (side == -1), 0.5 * fa, fa)
        a, fa = np.where(left, x, a), np.where(left, fx, fa)
        b, fb = np.where(left, b, x), np.where(left, fb, fx)
        side = np.where(left, 1, -1)
        if np.all((b - a <= tol * np.maximum(1.0, np.abs(a))) | (fx == 0)):
            break
    return x


def _link(lw, zeros):
    """Join the zeros of neighbouring trajectories into curves.  ``zeros[j]`` is the sorted array of
    zero depths s of trajectory j (ln w ``lw[j]``).  Equal counts: the i-th to the i-th.  Otherwise the
    surplus zeros meet pairwise (a curve turning in w_top between the two trajectories): the closest
    adjacent pairs of the fuller side are joined, the rest in order.  Returns the curves as lists of
    (j, i) in traversal order."""
    adj = {}

    def add(p, q):
        adj.setdefault(p, []).append(q)
        adj.setdefault(q, []).append(p)

    for j in range(len(zeros) - 1):
        a, b = zeros[j], zeros[j + 1]
        if a.size == b.size:
            for i in range(a.size):
                add((j, i), (j + 1, i))
            continue
        big, small, jb, js = (a, b, j, j + 1) if a.size > b.size else (b, a, j + 1, j)
        surplus = big.size - small.size
        free = list(range(big.size))
        pairs = []
        while surplus >= 2 and len(free) >= 2:
            gaps = [(big[free[k + 1]] - big[free[k]], k) for k in range(len(free) - 1)]
            _, k = min(gaps)
            pairs.append((free[k], free[k + 1]))
            del free[k:k + 2]
            surplus -= 2
        for p, q in pairs:
            add((jb, p), (jb, q))
        for i_small, i_big in zip(range(small.size), free):
            add((js, i_small), (jb, i_big))
    seen, curves = set(), []
    nodes = [(j, i) for j in range(len(zeros)) for i in range(zeros[j].size)]
    ends = [n for n in nodes if len(adj.get(n, [])) <= 1] + nodes
    for start in ends:
        if start in seen:
            continue
        path, prev, cur = [], None, start
        while cur is not None and cur not in seen:
            seen.add(cur)
            path.append(cur)
            nxt = [q for q in adj.get(cur, []) if q != prev and q not in seen]
            prev, cur = cur, (nxt[0] if nxt else None)
        curves.append(path)
    return curves


class _Family:
    """The trajectories of a range census: ln w_top, their flights and zeros in [s_lo, s_hi]."""

    def __init__(self, td, s_lo, s_hi, opt):
        self.td, self.s_lo, self.s_hi, self.opt = td, s_lo, s_hi, opt
        self.lw = np.array([])
        self.per = []          # zero depths of each trajectory, sorted
        self.owner = []        # (flight index, column)
        self.flights = []

    def add(self, lw_new, limits=False):
        """Integrate the trajectories ``lw_new`` (ln w_top) and find their zeros; with ``limits``, the two
        limit trajectories too, in the same batch (their flight and columns are ``self.limits``)."""
        lw_new = np.setdiff1d(np.asarray(lw_new, dtype=float), self.lw)
        if not lw_new.size:
            return
        w = np.exp(lw_new)
        if limits:
            s0 = np.concatenate([self.td.start_s(w), np.full(2, self.s_lo - LIMIT_LEAD)])
            fl = fly(self.td, np.concatenate([w, [W_HOT_LIMIT, W_COLD_LIMIT]]), self.s_hi, rtol=self.opt.rtol_scan,
                     s_start=s0)
            self.limits = (fl, (w.size, w.size + 1))
        else:
            fl = fly(self.td, w, self.s_hi, rtol=self.opt.rtol_scan)
        self.flights.append(fl)
        c, z = _zeros_along(self.td, fl, np.arange(lw_new.size), self.s_lo, self.s_hi)
        lw = np.concatenate([self.lw, lw_new])
        per = self.per + [np.sort(z[c == k]) for k in range(lw_new.size)]
        owner = self.owner + [(len(self.flights) - 1, k) for k in range(lw_new.size)]
        order = np.argsort(lw)
        self.lw, self.per, self.owner = lw[order], [per[k] for k in order], [owner[k] for k in order]

    @property
    def size(self):
        return self.lw.size

    def end(self, j) -> float:
        """Where trajectory ``j`` ended: the bottom of the window, or above it if it blew up."""
        f_idx, col = self.owner[j]
        return float(self.flights[f_idx].end[col])

    def counts(self):
        return np.array([z.size for z in self.per])


def _follow_curve_ends(fam, opt, z_lo, z_hi, points, beside):
    """Look closer at the ends of the zero curves: for up to EDGE_LEVELS rounds, every curve end (j, i)
    whose zero z lies in (z_lo, z_hi), not at the grid's ends, and whose neighbour k (not on the curve)
    has ``beside(k, z)``, gets ``points`` trajectories between j and k (while their gap in ln w_top is
    above the resolution), all in one batch a round."""
    for _ in range(EDGE_LEVELS):
        look = set()
        for path in _link(fam.lw, fam.per):
            for end, inner in ((path[0], path[1] if len(path) > 1 else None), (path[-1], path[-2] if len(path) > 1
                                                                                 else None)):
                j, i = end
                z = fam.per[j][i]
                if not (z_lo < z < z_hi) or j in (0, fam.size - 1):
                    continue
                for k in (j - 1, j + 1):
                    if (inner is None or k != inner[0]) and beside(k, z):
                        lo_, hi_ = sorted((j, k))
                        if fam.lw[hi_] - fam.lw[lo_] > opt.resolution:
                            look.add((lo_, hi_))
        if not look:
            return
        fam.add(np.concatenate([np.linspace(fam.lw[a], fam.lw[b], points + 2)[1:-1] for a, b in sorted(look)]))


def _range_family(td, lo, hi, opt, nus=SURFACE_NUS):
    """The trajectories of a range census with their zeros, curves and the numbers of every zero."""
    cos_a = td.cos_a
    s_lo, s_hi = math.log(lo * cos_a), math.log(hi * cos_a)
    fam = _Family(td, s_lo, s_hi, opt)
    fam.add(np.log(_grid(min(opt.w_lo, RANGE_W_LO), opt.w_hi, opt.per_decade)), limits=True)
    s_grid = np.linspace(s_lo, s_hi, 65)
    fl_l, (c_hot, c_cold) = fam.limits
    r_hot, r_cold = _residual_along(td, fl_l, c_hot, s_grid), _residual_along(td, fl_l, c_cold, s_grid)
    # extend the range while an end is not in its limit away from the limit's asymptotes
    for _ in range(8):
        ends = _range_ends(td, fam, s_grid, r_hot, r_cold)
        grow = [e for e in ends if e.widen and ((e.side == "hot" and e.w < opt.w_max) or
                                                (e.side == "cold" and e.w > opt.w_min))]
        if not grow:
            break
        for e in grow:
            if e.side == "hot":
                fam.add(np.log(_grid(e.w, min(e.w * 100.0, opt.w_max), opt.per_decade))[1:])
            else:
                fam.add(np.log(_grid(max(e.w / 100.0, opt.w_min), e.w, opt.per_decade))[:-1])
    # refine in w_top where the number of zeros changes between neighbours: REFINE_POINTS more
    # trajectories in each such gap, all in one batch
    counts = fam.counts()
    gaps = np.nonzero((counts[:-1] != counts[1:]) & (np.diff(fam.lw) > opt.resolution))[0]
    if gaps.size:
        fam.add(np.concatenate([np.linspace(fam.lw[i], fam.lw[i + 1], REFINE_POINTS + 2)[1:-1] for i in gaps]))
    # a curve that ends inside the window and inside the range of w_top leaves through the edge of a
    # blow-up (its trajectories' zeros run to the bottom of the window as w_top nears the edge, where
    # the neighbours blow up above it): look closer between its last trajectory and the next, until it
    # reaches the window's edge or the interval is below the resolution
    margin = 1e-6 * max(1.0, abs(s_hi))
    _follow_curve_ends(fam, opt, s_lo + margin, s_hi - margin, REFINE_POINTS, lambda k, z: fam.end(k) < z)
    # a zero curve cannot end inside the window: one whose last point lies farther than EXIT_GAP from the
    # window's edges, next to a trajectory that went deeper than that point (one that ended above it is
    # the call above's), leaves through an edge within one grid step (a branch nearly level in w_top)
    # or turns there: look closer, so that the curve has points up to where it goes (a count of states
    # at a holdup reads the curve there)
    _follow_curve_ends(fam, opt, s_lo + EXIT_GAP, s_hi - EXIT_GAP, EDGE_POINTS, lambda k, z: fam.end(k) >= z)
    # densify where a curve's consecutive points lie far apart in holdup (a branch nearly level in
    # w_top): trajectories at the midpoints, one batch
    curves = _link(fam.lw, fam.per)
    mids = []
    for path in curves:
        for (ja, ia), (jb, ib) in zip(path[:-1], path[1:]):
            if ja != jb and abs(fam.per[ja][ia] - fam.per[jb][ib]) > DENSE_GAP:
                mids.append(0.5 * (fam.lw[ja] + fam.lw[jb]))
    if mids:
        fam.add(np.unique(mids))
    ends = _range_ends(td, fam, s_grid, r_hot, r_cold)
    curves = _link(fam.lw, fam.per)
    # numbers of every zero point, flight by flight
    by_key = {}
    for f_idx, fl_ in enumerate(fam.flights):
        keys, cols, sw, wt = [], [], [], []
        for j in range(fam.size):
            if fam.owner[j][0] != f_idx:
                continue
            for i, z in enumerate(fam.per[j]):
                keys.append((j, i))
                cols.append(fam.owner[j][1])
                sw.append(z)
                wt.append(math.exp(fam.lw[j]))
        for key, nums in zip(keys, _numbers(td, fl_, cols, sw, wt, nus)):
            by_key[key] = nums
    ends = tuple(End(side=e.side, w=e.w, certified=e.certified, asymptotes=e.asymptotes, note=e.note) for e in ends)
    return fam, curves, by_key, ends


def _census_range(scene, lo, hi, opt, solver):
    td = TopDown(scene)
    fam, curves, by_key, ends = _range_family(td, lo, hi, opt)
    # an extremum of the depth at the range's edge is where a curve leaves the range (the zeros beyond it
    # are not searched), not a fold
    folds = [f for f in _folds(td, curves, fam.lw, fam.per, opt)
             if lo * (1 + FOLD_EDGE) < f.holdup < hi * (1 - FOLD_EDGE)]
    curve = _curve_table(by_key, curves)
    cert = (f"zero curves of the wall residual for holdups {lo:g}-{hi:g} and w_top in [{math.exp(fam.lw[0]):.3g}, "
            f"{math.exp(fam.lw[-1]):.3g}] ({fam.size + 2} trajectories, {len(curves)} curve(s), {len(folds)} "
            f"fold(s)); " + "; ".join(e.note for e in ends))
    return Census(scene=scene, holdups=(lo, hi), height=None, surface_nu=1e-2, states=(), curve=curve,
                  folds=tuple(folds), ends=ends, w_range=(float(math.exp(fam.lw[0])), float(math.exp(fam.lw[-1]))),
                  trajectories=fam.size + 2, certificate=cert, resolution=opt.resolution)


#: the holdups a height census searches, as multiples of the height: a mean nu of 0.002 to 0.75
#: (nu_m = 0.644, and the material above H(surface_nu) adds to the holdup)
HEIGHT_RANGE = (2e-3, 0.75)


def _census_height(scene, H, nu_s, opt, solver):
    """The states whose H(nu_s) is H: the range census, then each crossing of H along a curve refined
    by one batch of CLUSTER trajectories between its two points (Chebyshev interpolants of H and of
    the depth in ln w_top, as for the folds), then polished."""
    td = TopDown(scene)
    lo, hi = max(1e-3, HEIGHT_RANGE[0] * H), HEIGHT_RANGE[1] * H
    nus = tuple(sorted(set(SURFACE_NUS) | {nu_s}))
    fam, curves, by_key, ends = _range_family(td, lo, hi, opt, nus)
    cands = []
    for path in curves:
        for k in range(len(path) - 1):
            (ja, ia), (jb, ib) = path[k], path[k + 1]
            Ha, Hb = by_key[(ja, ia)]["height"][nu_s], by_key[(jb, ib)]["height"][nu_s]
            if ja != jb and np.isfinite(Ha) and np.isfinite(Hb) and (Ha - H) * (Hb - H) <= 0:
                cands.append((min(fam.lw[ja], fam.lw[jb]), max(fam.lw[ja], fam.lw[jb]),
                              min(fam.per[ja][ia], fam.per[jb][ib]), max(fam.per[ja][ia], fam.per[jb][ib])))
    found = []
    if cands:
        pts = np.concatenate([_lobatto(a, b) for a, b, _, _ in cands])
        s_top = max(c[3] for c in cands) + 0.3
        s0 = np.minimum(td.start_s(np.exp(pts)), min(c[2] for c in cands) - 26.0)
        fl = fly(td, np.exp(pts), s_top, rtol=opt.rtol, s_start=s0)
        for q, (a, b, sa, sb) in enumerate(cands):
            cols = np.arange(q * CLUSTER, (q + 1) * CLUSTER)
            c, z = _zeros_along(td, fl, cols, sa - 0.3, sb + 0.3)
            x = pts[cols]
            guess = sa + (sb - sa) * (x - a) / (b - a) if b > a else np.full(x.size, sa)
            zs = np.array([(z[c == col][np.argmin(np.abs(z[c == col] - g))] if np.any(c == col) else np.nan)
                           for col, g in zip(cols, guess)])
            ok = np.isfinite(zs)
            if ok.sum() < 6:
                continue
            members = _numbers(td, fl, cols[ok], zs[ok], np.exp(x[ok]), nus)
            Hs = np.array([mm["height"][nu_s] for mm in members])
            good = np.isfinite(Hs)
            if good.sum() < 6:
                continue
            xx, hh, ss = x[ok][good], Hs[good], zs[ok][good]
            members = [mm for mm, g in zip(members, good) if g]
            deg = min(xx.size - 1, CLUSTER - 1)
            fit = _cheb_fit(xx, hh - H, a, b, deg)
            sg = np.nonzero(np.sign(hh[:-1] - H) * np.sign(hh[1:] - H) <= 0)[0]
            for i in sg:
                root = _poly_root(fit, a, b, xx[i], xx[i + 1])
                if root is None:
                    continue
                root_low = _poly_root(_cheb_fit(xx, hh - H, a, b, deg - 2), a, b, xx[i], xx[i + 1])
                t = (2 * root - (a + b)) / (b - a)
                s_star = float(_cheb_fit(xx, ss, a, b, deg)(t))
                st = _interpolated_state(members, xx, a, b, root, deg)
                st["holdup"] = math.exp(s_star) / td.cos_a
                conv = root_low is not None and abs(root - root_low) <= 1e-9 * max(1.0, abs(root))
                if not conv:
                    # the interpolant along the curve is not consistent (a steep or turning stretch):
                    # the secant in the holdup, each step a census of the zero near this w_top
                    better = _height_by_secant(td, H, nu_s, st["holdup"], st["w_top"], opt, nus)
                    if better is not None:
                        found.append(better)
                    continue
                near = int(np.argmin(np.abs(xx - root)))
                col = int(cols[ok][good][near])
                found.append((root, st, math.nan, 0.0, fl, col, conv))
    # two crossings refined to the same state (a secant from a poor estimate) count once
    unique = []
    for f in found:
        if not any(abs(f[1]["holdup"] - g[1]["holdup"]) <= 1e-7 * g[1]["holdup"] and
                   abs(f[1]["slip_velocity"] - g[1]["slip_velocity"]) <= 1e-7 * abs(g[1]["slip_velocity"])
                   for g in unique):
            unique.append(f)
    states = _finish(scene, unique, td, opt, solver)
    curve = _curve_table(by_key, curves)
    cert = (f"{len(states)} state(s) with H({nu_s:g}) = {H:g} on the zero curves for holdups {lo:.3g}-{hi:.3g} "
            f"({fam.size + 2} trajectories); " + "; ".join(e.note for e in ends))
    return Census(scene=scene, holdups=(lo, hi), height=H, surface_nu=nu_s, states=states, curve=curve, folds=(),
                  ends=ends, w_range=(float(math.exp(fam.lw[0])), float(math.exp(fam.lw[-1]))),
                  trajectories=fam.size + 2 + CLUSTER * len(cands), certificate=cert, resolution=opt.resolution)


#: secant steps in the holdup at most, for a height state whose curve interpolant was not consistent
HEIGHT_SECANT_STEPS = 8


def _local_state(td, m, w0, opt, nus, half=0.3):
    """The zero of r at holdup ``m`` nearest to ln w0 within +-``half`` in ln w_top, refined
    (:func:`_refine`); None if there is none."""
    s_m = math.log(m * td.cos_a)
    lw = np.linspace(math.log(w0) - half, math.log(w0) + half, 17)
    r, _ = _residual_at(td, np.exp(lw), s_m, opt.rtol_scan)
    idx, exact, _ = _brackets(lw, r)
    brackets = [(lw[i], lw[i + 1]) for i in idx] + [(lw[i] - 1e-6, lw[i] + 1e-6) for i in exact]
    if not brackets:
        return None
    a, b = min(brackets, key=lambda ab: abs(0.5 * (ab[0] + ab[1]) - math.log(w0)))
    found = _refine(td, s_m, [(a, b)], opt, nus)
    return found[0] if found else None


def _height_by_secant(td, H, nu_s, m0, w0, opt, nus):
    """The state with H(nu_s) = H on the curve through (m0, w0), by the secant in ln m, each step the
    zero nearest to the last w_top at that holdup; None if the zero is lost or it does not converge."""
    pts = []
    m, w = m0, w0
    for _ in range(HEIGHT_SECANT_STEPS):
        got = _local_state(td, m, w, opt, nus)
        if got is None or not math.isfinite(got[1]["height"][nu_s]):
            return None
        Hm = got[1]["height"][nu_s]
        pts.append((math.log(m), Hm - H))
        w = got[1]["w_top"]
        if abs(Hm - H) <= 1e-10 * H:
            root, st, slope, err, fl, col, conv = got
            return root, st, slope, err, fl, col, conv
        if len(pts) == 1:
            lm = math.log(m) + math.log(H / Hm)          # H roughly in proportion to the holdup
        else:
            (x0, f0), (x1, f1) = pts[-2], pts[-1]
            lm = x1 - f1 * (x1 - x0) / (f1 - f0) if f1 != f0 else x1
        m = math.exp(lm)
    return None


def _interpolated_state(members, x, a, b, root, deg):
    """The numbers of the member nearest to ``root`` with NUMBER_FIELDS, the heights and the mean nus
    replaced by their Chebyshev interpolants at ``root``."""
    near = int(np.argmin(np.abs(x - root)))
    st = dict(members[near])
    # every interpolated number in one least-squares solve: (key, nu_s or None) and its members' values
    which = [(key, None) for key in NUMBER_FIELDS] + [(key, nu_s) for key in ("height", "mean_nu")
                                                       for nu_s in members[near][key]]
    vs = [np.array([mm[key] if nu_s is None else mm[key][nu_s] for mm in members], dtype=float)
          for key, nu_s in which]
    fin = [k for k, v in enumerate(vs) if np.all(np.isfinite(v))]
    got = dict(zip(fin, _cheb_values(x, np.column_stack([vs[k] for k in fin]), a, b, deg, root))) if fin else {}
    for k, (key, nu_s) in enumerate(which):
        if nu_s is None and k in got:
            st[key] = float(got[k])
    for key in ("height", "mean_nu"):
        st[key] = ByNu({nu_s: float(got[k]) if k in got else members[near][key][nu_s]
                        for k, (kk, nu_s) in enumerate(which) if kk == key})
    st["w_top"] = float(np.exp(root))
    return st


#: consecutive points of a curve farther apart than this in ln N get a trajectory between them
DENSE_GAP = math.log(1.25)
#: a curve end farther than this in ln N from the window's edges, next to a trajectory with fewer zeros
#: in the window, is followed toward the edge it leaves by (``_range_family``)
EXIT_GAP = math.log(1.02)
#: a range census starts its grid this cold (the packed branches of deep columns need it)
RANGE_W_LO = 1e-4
#: trajectories added in each gap of the grid where the number of zeros changes between neighbours
REFINE_POINTS = 7
#: the columns of ``Census.curve``
CURVE_COLUMNS = ("curve", "holdup", "w_top", "slip_velocity", "surface_velocity", "flow_rate", "height",
                 "max_nu", "wall_nu", "near_packed_share", "class", "regime")


def _curve_table(by_key, curves):
    rows = {k: [] for k in CURVE_COLUMNS}
    for c, path in enumerate(curves):
        for key in path:
            n = by_key[key]
            vals = dict(curve=c, holdup=n["holdup"], w_top=n["w_top"], slip_velocity=n["slip_velocity"],
                        surface_velocity=n["surface_velocity"], flow_rate=n["flow_rate"], height=n["height"][1e-2],
                        max_nu=n["max_nu"], wall_nu=n["wall_nu"],
                        near_packed_share=n["near_packed_shares"][NEAR_PACKED_GAPS[0]], **{"class": n["verdict"]},
                        regime=n["regime"])
            for k in CURVE_COLUMNS:
                rows[k].append(vals[k])
    return {k: np.array(v) for k, v in rows.items()}


#: passes of the fold refinement at most; each narrows the window around the fold
FOLD_PASSES = 4
#: a turn of a zero curve counts as a fold only if the curve then moves back by more than this
#: many times ``rtol_scan`` in s = ln(holdup cos alpha): a curve that runs vertically into the cold
#: asymptote jitters by ~1e-10 in s, and each jitter is not a fold
FOLD_MIN_TURN = 100.0


def _turns(v, tol):
    """Interior indices where the sequence ``v`` turns, ignoring excursions of at most ``tol``: an
    extreme of a monotone run counts once the sequence has moved back from it by more than ``tol``."""
    out = []
    hi = lo = 0
    d = 0
    for k in range(1, len(v)):
        if d == 0:
            hi = k if v[k] > v[hi] else hi
            lo = k if v[k] < v[lo] else lo
            if v[hi] - v[lo] > tol:
                d = 1 if hi > lo else -1
        elif d == 1:
            if v[k] > v[hi]:
                hi = k
            elif v[hi] - v[k] > tol:
                out.append(hi)
                d, lo = -1, k
        else:
            if v[k] < v[lo]:
                lo = k
            elif v[k] - v[lo] > tol:
                out.append(lo)
                d, hi = 1, k
    return [k for k in out if 0 < k < len(v) - 1]


def _folds(td, curves, lw, per, opt):
    """Folds in holdup: interior extrema of s along each curve.  Each is refined by the Chebyshev
    interpolant of s(ln w_top) through CLUSTER points integrated at ``opt.rtol`` (the zero nearest to
    the fold's depth on each), its extremum taken; the difference from the interpolant two degrees
    lower is the accuracy, and the window is narrowed around the extremum until that is below
    1e-9 of the holdup (or FOLD_PASSES passes)."""
    cands = []
    for path in curves:
        for k in _turns([per[j][i] for j, i in path], FOLD_MIN_TURN * opt.rtol_scan):
            (j0, i0), (j1, i1), (j2, i2) = path[k - 1], path[k], path[k + 1]
            if len({j0, j1, j2}) < 3:
                continue
            s0, s1, s2 = per[j0][i0], per[j1][i1], per[j2][i2]
            if (s1 - s0) * (s2 - s1) <= 0:
                a, b = min(lw[j0], lw[j2]), max(lw[j0], lw[j2])
                # the first window: a third of the span around the parabola's vertex through the three
                # (centred and scaled: through three close points far from ln w = 0 the plain fit is
                # poorly conditioned)
                h = max(b - a, 1e-300)
                x3, y3 = (np.array([lw[j0], lw[j1], lw[j2]]) - lw[j1]) / h, np.array([s0, s1, s2])
                c2 = np.polyfit(x3, y3, 2)
                xv = lw[j1] + h * (-c2[1] / (2 * c2[0])) if c2[0] != 0 else lw[j1]
                xv = min(max(xv, a), b)
                half = (b - a) / 6.0
                cands.append([max(a, xv - half), min(b, xv + half), s1, "max" if s1 >= max(s0, s2) else "min",
                              math.nan, math.inf, xv])
    todo = list(range(len(cands)))
    for _pass in range(FOLD_PASSES):
        if not todo:
            break
        pts = np.concatenate([_lobatto(cands[q][0], cands[q][1]) for q in todo])
        s_top = max(cands[q][2] for q in todo) + 0.5
        fl = fly(td, np.exp(pts), s_top, rtol=opt.rtol)
        nxt = []
        for n, q in enumerate(todo):
            a, b, s1, kind = cands[q][:4]
            cols = np.arange(n * CLUSTER, (n + 1) * CLUSTER)
            c, z = _zeros_along(td, fl, cols, s1 - 0.5, s1 + 0.5)
            zs = np.array([(z[c == col][np.argmin(np.abs(z[c == col] - s1))] if np.any(c == col) else np.nan)
                           for col in cols])
            x = pts[cols]
            ok = np.isfinite(zs)
            if ok.sum() < 6:
                continue
            deg = min(int(ok.sum()) - 1, CLUSTER - 1)
            hi_fit = _cheb_fit(x[ok], zs[ok], a, b, deg)
            lo_fit = _cheb_fit(x[ok], zs[ok], a, b, deg - 2)
            tt = np.linspace(-1, 1, 2001)
            vals = hi_fit(tt)
            t_star = float(tt[int(np.argmax(vals) if kind == "max" else np.argmin(vals))])
            roots = hi_fit.deriv().roots()
            real = roots[np.abs(roots.imag) < 1e-9].real
            real = real[(real > -1) & (real < 1)]
            if real.size:
                t_star = float(real[np.argmin(np.abs(real - t_star))])
            s_f = float(hi_fit(t_star))
            x_star = 0.5 * (a + b) + 0.5 * (b - a) * t_star
            acc = abs(s_f - float(lo_fit(t_star)))
            cands[q][2], cands[q][4], cands[q][5], cands[q][6] = s_f, s_f, acc, x_star
            if acc > 1e-9 and _pass < FOLD_PASSES - 1:
                half = 0.25 * (b - a)
                cands[q][0], cands[q][1] = x_star - half, x_star + half
                nxt.append(q)
        todo = nxt
    out = []
    for a, b, s1, kind, s_f, acc, x_star in cands:
        s_use = s_f if math.isfinite(s_f) else s1
        m_f = math.exp(s_use) / td.cos_a
        out.append(Fold(holdup=m_f, w_top=math.exp(x_star), accuracy=m_f * acc if math.isfinite(acc) else math.inf,
                        kind=kind))
    return out


@dataclass(frozen=True)
class _RangeEnd:
    side: str
    w: float
    certified: bool
    asymptotes: tuple
    note: str
    widen: bool


def _range_ends(td, fam, s_grid, r_hot, r_cold):
    """The ends of the w_top range over the holdups of ``s_grid``: where the end trajectory is in its
    limit's half-neighbourhood (:func:`_end_certified`'s first rule) the end is certified; the limit
    residual's zeros are asymptotes (a branch of states runs to that end there), and an uncertified
    stretch that holds no asymptote asks for a wider range (``widen``)."""
    out = []
    for side, j, r_lim in (("hot", fam.size - 1, r_hot), ("cold", 0, r_cold)):
        f_idx, col = fam.owner[j]
        r_end = _residual_along(td, fam.flights[f_idx], col, s_grid)
        with np.errstate(all="ignore"):
            both_blown = np.isinf(r_end) & np.isinf(r_lim)
            ok = ~np.isnan(r_lim) & (np.sign(r_end) == np.sign(r_lim)) & \
                (both_blown | (np.abs(r_end - r_lim) < 0.5 * np.abs(r_lim)) |
                 ((np.abs(r_lim) > np.abs(r_end)) & (np.abs(r_lim) > 1e30)))
        ch = np.nonzero(np.sign(r_lim[:-1]) * np.sign(r_lim[1:]) < 0)[0]
        asym_s = [0.5 * (s_grid[i] + s_grid[i + 1]) for i in ch]
        asym = tuple(float(math.exp(a) / td.cos_a) for a in asym_s)
        bad = np.nonzero(~ok)[0]
        # uncertified grid points that are not next to an asymptote call for a wider range
        near = np.zeros(s_grid.size, dtype=bool)
        for i in ch:
            near[max(0, i - 1):i + 3] = True
        widen = bool(np.any(~ok & ~near))
        limit = "dilute" if side == "hot" else "packed"
        beyond = "above" if side == "hot" else "below"
        w_end = math.exp(fam.lw[j])
        to = "infinity" if side == "hot" else "0"
        asym_text = (f"; a branch of states runs to w_top -> {to} at holdup {', '.join(f'{a:.4g}' for a in asym)} "
                     f"(where the {limit}-limit residual vanishes)") if asym else ""
        if not bad.size:
            note = f"no zero for w_top {beyond} {w_end:.3g} at any holdup of the range ({limit} limit reached)"
        elif not widen:
            note = (f"no zero for w_top {beyond} {w_end:.3g} except next to the asymptote(s)")
        else:
            m_bad = np.exp(s_grid[bad]) / td.cos_a
            note = (f"not certified: for w_top {beyond} {w_end:.3g} the {limit} limit is not reached at holdups "
                    f"{m_bad.min():.4g}-{m_bad.max():.4g}; states may lie {beyond}")
        out.append(_RangeEnd(side=side, w=w_end, certified=not widen, asymptotes=asym, note=note + asym_text,
                             widen=widen))
    return out
