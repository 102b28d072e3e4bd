"""Pseudo-arclength continuation of steady solutions in one scalar scene parameter.

A branch point is a converged profile y(x) of the overburden formulation together with
the parameter lambda.  From two points the secant gives the tangent (y', lambda'); the
next point solves the collocation system augmented by the arclength condition

    (1/X) int_0^X sum_i c_i (y_i - ybar_i) ydot_i dx + c_lam (lam - lambar) lamdot = ds,

written for ``solve_bvp`` as a fifth state I' = (1/X) sum_i c_i (y_i - ybar_i) ydot_i with
I(0) = 0 and lambda as its unknown parameter.  The weights c_i = 1/scale_i^2 make the
states comparable.  The ODE Jacobian is the generated analytic one; the derivatives in
lambda (d rhs/d lam, d bc/d lam) are central differences, since lambda enters through
the wall constants and the inclination in ways the generated code does not expose.

Folds are where lambda turns back: the sign of lamdot changes between consecutive
points.  The fold's parameter value is estimated by the vertex of the parabola lambda(s)
through the three points around the turn; the estimate is repeated with the step
quartered and the difference of the two is reported as its accuracy.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from dataclasses import fields as dc_fields

import numpy as np

from ..model import CONTINUABLE
from ..solve.attempt import Attempt, frozen, to_solution
from ..solve.continuation import scene_at, warm_solve
from ..solve.options import SolverOptions
from ..solve.problem import Problem
from ..solve.solution import FlowScalars, Solution

#: The numbers of FlowScalars a branch's table lists by name (the holdup is the state's coordinate on a
#: holdup branch; heights and means follow at two surface nus).
BRANCH_FIELDS = tuple(f.name for f in dc_fields(FlowScalars) if f.type == "float" and f.name != "holdup")


@dataclass
class BranchPoint:
    """One converged point of a branch; ``solution`` is the full Solution there."""

    value: float
    s: float                     # arclength from the start (weighted norm)
    solution: Solution
    fold: bool = False           # lambda turns back at this point
    stability: object = None     # its linear stability, when computed (studies.stability.branch_stability)


@dataclass
class Branch:
    """A continued branch: its points, the folds found, and why it stopped."""

    param: str
    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)    # dicts: value, accuracy, index, fields at the fold
    fold_rows: list = field(default_factory=list)  # BranchPoints of the fold refinements, nearest the turn
    stop_reason: str = ""
    wall_time_s: float = 0.0

    def table(self):
        """Rows (arclength, param, fields..., H(1e-2), H(1e-3), mean nu(1e-3), mean nu(1e-2), growth rate,
        unstable eigenvalues, stable (1, 0; empty where not computed or not certain), fold, class) for CSV
        output.

        Every converged point is listed with the scalars of its state, in arclength order,
        the refined fold points among them (``fold`` 1; the branch points themselves 0);
        ``class`` is its admissibility (flowing, plug, nonphysical): only flowing points are
        flows.
        """
        rows = []
        for p in sorted(self.points + self.fold_rows, key=lambda q: q.s):
            st = p.solution.state
            sb = p.stability
            stab = ([math.nan] * 3 if sb is None else
                    [sb.growth_rate, float(sb.unstable_eigenvalues) if sb.status != "failed" else math.nan,
                     math.nan if sb.stable is None else float(sb.stable)])
            rows.append([p.s, p.value] + [getattr(st, f) for f in BRANCH_FIELDS]
                        + [st.height[1e-2], st.height[1e-3], st.mean_nu[1e-3], st.mean_nu[1e-2]] + stab
                        + [int(p in self.fold_rows), p.solution.verdict])
        return rows

    @property
    def header(self):
        return ["arclength", self.param, *BRANCH_FIELDS, "height_0.01", "height_0.001", "mean_nu_0.001",
                "mean_nu_0.01", "growth_rate", "unstable_eigenvalues", "stable", "fold", "class"]


class _Rows:
    """A piecewise polynomial restricted to its first four rows (the physical states)."""

    def __init__(self, pp):
        self.pp = pp

    def __call__(self, x):
        return self.pp(x)[:4]

    def derivative(self):
        return _Rows(self.pp.derivative())


class _OutOfRange(Exception):
    """The parameter left the range where the scene is valid (raised from inside solve_bvp)."""


def _problem(scene, param, value):
    """The Problem at ``param`` = value; _OutOfRange where the scene is not valid there."""
    try:
        with warnings.catch_warnings():
            # mu, mu_w may cross the 'slightly frictional' bound along a branch; say it once, not per evaluation
            warnings.filterwarnings("ignore", message=".*slightly frictional", category=UserWarning)
            return Problem.from_scene(scene_at(scene, param, value))
    except ValueError as e:
        raise _OutOfRange(str(e)) from None


#: Relative step of the central differences in the parameter (d rhs/d lambda, d bc/d lambda):
#: near the cube root of machine epsilon times the parameter's scale, so the truncation and
#: rounding errors balance (~1e-11 relative).
DLAMBDA = 1e-6


def _step(scene, param, ybar, ydot, lbar, ldot, ds, weights, c_lam, x_mesh, y_guess, l_guess, opt):
    """Solve the augmented system once; returns (res, lambda) or (None, reason)."""
    X = float(x_mesh[-1])
    try:
        P0 = _problem(scene, param, l_guess)
    except _OutOfRange as e:           # the predictor left the scene's valid range
        return None, f"the parameter left its valid range ({e})"
    rhs_g, jac_g, bc_g, bcj_g = P0.generated("overburden")
    clo = P0.closure
    dl = DLAMBDA * max(abs(l_guess), 1.0)

    def pvec(lam):            # the core parameters and the wall's constants (a wall parameter moves k)
        P_ = _problem(scene, param, lam)
        return P_.p, P_.k

    # One entry, keyed by the exact lambda on purpose: a miss by round-off only recomputes the
    # parameter vectors at the lambda asked for; a key rounded to fewer digits could hand back
    # those of a neighbouring lambda and change the residual solve_bvp sees.
    cache = {}

    def pp(lam):
        key = float(lam)
        if key not in cache:
            cache.clear()
            cache[key] = (pvec(key), pvec(key + dl), pvec(key - dl))
        return cache[key]

    def fun(x, Y, p):
        lam = p[0]
        pv = pp(lam)[0][0]
        y = Y[:4]
        f = rhs_g(x, y, pv, clo)
        g = np.sum(weights[:, None] * (y - ybar(x)) * ydot(x), axis=0) / X
        return np.vstack([f, g])

    def fun_jac(x, Y, p):
        lam = p[0]
        pv, pplus, pminus = (v[0] for v in pp(lam))
        y = Y[:4]
        J = jac_g(x, y, pv, clo)
        m = x.size
        dfdy = np.zeros((5, 5, m))
        dfdy[:4, :4] = J
        dfdy[4, :4] = weights[:, None] * ydot(x) / X
        dfdp = np.zeros((5, 1, m))
        dfdp[:4, 0] = (rhs_g(x, y, pplus, clo) - rhs_g(x, y, pminus, clo)) / (2 * dl)
        return dfdy, dfdp

    def bc(Ya, Yb, p):
        lam = p[0]
        pv, kv = pp(lam)[0]
        r = bc_g(Ya[:4], Yb[:4], pv, kv, clo)
        return np.concatenate([r, [Ya[4], Yb[4] + c_lam * (lam - lbar) * ldot - ds]])

    def bc_jac(Ya, Yb, p):
        lam = p[0]
        (pv, kv), (pplus, kplus), (pminus, kminus) = pp(lam)
        Ja, Jb = bcj_g(Ya[:4], Yb[:4], pv, kv, clo)
        A = np.zeros((6, 5))
        B = np.zeros((6, 5))
        A[:4, :4], B[:4, :4] = Ja, Jb
        A[4, 4] = 1.0
        B[5, 4] = 1.0
        dp = np.zeros((6, 1))
        dp[:4, 0] = (bc_g(Ya[:4], Yb[:4], pplus, kplus, clo)
                     - bc_g(Ya[:4], Yb[:4], pminus, kminus, clo)) / (2 * dl)
        dp[5, 0] = c_lam * ldot
        return A, B, dp

    Y0 = np.vstack([y_guess, np.zeros(x_mesh.size)])
    from scipy.integrate import solve_bvp     # here, not at import: a census imports no SciPy
    try:
        with np.errstate(all="ignore"):     # a Newton iterate far from the branch can overflow the model
            res = solve_bvp(fun, bc, x_mesh, Y0, p=[l_guess], fun_jac=fun_jac, bc_jac=bc_jac,
                            tol=opt.tol, bc_tol=opt.tol, max_nodes=opt.max_nodes)
    except _OutOfRange as e:           # the parameter left the scene's valid range
        return None, f"the parameter left its valid range ({e})"
    if res.status != 0 or not np.all(np.isfinite(res.y)):
        return None, f"the augmented solve failed ({res.message})"
    return res, float(res.p[0])


def _as_solution(scene, param, res, lam, opt, t0) -> Solution:
    P = _problem(scene, param, lam)
    sub = _SubResult(res)
    att = Attempt("converged", res.message, res.x, res.y[:4], sub, float(np.max(res.rms_residuals)))
    if frozen(P, res.x, res.y[:4], "overburden"):
        att = Attempt("static_bed", "the branch reached the static bed", res.x, res.y[:4], sub)
    return to_solution(P, att, opt, f"arclength in {param}", t0=t0)


class _SubResult:
    """solve_bvp's result seen as the 4-state problem (the arclength state dropped)."""

    def __init__(self, res):
        self.x = res.x
        self.y = res.y[:4]
        self.sol = _Rows(res.sol)
        self.rms_residuals = res.rms_residuals
        self.message = res.message


def _weights(y):
    scale = np.max(np.abs(y), axis=1) + 1e-3
    return 1.0 / scale**2


def _diff(sa: Solution, sb: Solution, x):
    return sb.profiles.sol(x) - sa.profiles.sol(x)


#: Largest change of the parameter in one arclength step, as a share of the window: the
#: step grows by GROW after each success up to this, so that a branch covers its window.
MAX_PARAM_STEP = 0.05
GROW = 1.5
MAX_POINTS = 200
#: A branch whose parameter moves less than STALL_SHARE of the window over STALL_POINTS
#: points (no fold among them) approaches an asymptote: the state runs away there.
STALL_POINTS, STALL_SHARE = 8, 1e-3


def follow(start: Solution, param: str, lo: float, hi: float, first_step: float | None = None,
           max_points: int = MAX_POINTS, ds_max: float | None = None, options: SolverOptions | None = None,
           fold_refine: bool = True) -> Branch:
    """Follow the branch through ``start`` in ``param`` while lo <= param <= hi.

    Parameters
    ----------
    start : Solution
        A converged overburden-formulation solution.
    param : str
        One of ``bvp_chute.model.CONTINUABLE``.
    lo, hi : float
        The parameter window; the branch ends when it leaves it.
    first_step : float, optional
        The natural-parameter step that makes the second point (default 1 % of the window,
        signed toward the farther end).
    max_points : int
    ds_max : float, optional
        Largest arclength step (default: none; the parameter step is capped instead at
        MAX_PARAM_STEP of the window).
    options : SolverOptions, optional

    Returns
    -------
    Branch
        Points in arclength order; where the branch would leave the window, the last point
        is the state at the window's end (a natural-parameter solve there); each fold adds
        a row, the point of the refinement nearest the turn (``fold`` True).
    """
    if param not in CONTINUABLE:
        raise ValueError(f"param = {param!r} is not valid; allowed: {CONTINUABLE}")
    if not (lo < hi):
        raise ValueError(f"range = {lo!r}:{hi!r} is not valid; allowed: lo < hi")
    if start.status != "converged" or start.formulation != "overburden":
        raise ValueError("start must be a converged Solution of the overburden formulation")
    opt = options or SolverOptions(continuation=False)
    t0 = time.perf_counter()
    scene = start.scene
    v0 = float(getattr(scene, param))
    if not lo <= v0 <= hi:
        raise ValueError(f"{param} = {v0!r} of the start is outside the range {lo!r}:{hi!r}")
    br = Branch(param=param)
    br.points.append(BranchPoint(v0, 0.0, start))
    step = first_step if first_step is not None else 0.01 * (hi - lo) * (1 if hi - v0 >= v0 - lo else -1)
    try:
        scene2 = scene_at(scene, param, v0 + step)
    except ValueError as e:
        br.stop_reason = f"the second point {param} = {v0 + step:g} is not a valid scene ({e})"
        br.wall_time_s = time.perf_counter() - t0
        return br
    second = warm_solve(start, scene2, opt)
    if second.status != "converged":
        br.stop_reason = f"the second point {param} = {v0 + step:g} did not converge ({second.status})"
        br.wall_time_s = time.perf_counter() - t0
        return br
    x = start.s
    yA = start.profiles.sol(x)
    w = _weights(yA)
    c_lam = 1.0 / max(abs(v0), abs(step), 1e-3) ** 2
    d0 = _diff(start, second, x)
    ds = math.sqrt(float(np.mean(np.sum(w[:, None] * d0**2, axis=0))) + c_lam * step**2)
    br.points.append(BranchPoint(v0 + step, ds, second))
    ds_max = ds_max or math.inf
    dl_max = MAX_PARAM_STEP * (hi - lo)
    h = ds
    while len(br.points) < max_points:
        a, b = br.points[-2], br.points[-1]
        xb = b.solution.s
        yb = b.solution.profiles.sol(xb)
        span = b.s - a.s

        def ybar(xx, b=b):
            return b.solution.profiles.sol(xx)

        def ydot(xx, a=a, b=b, span=span):
            return (b.solution.profiles.sol(xx) - a.solution.profiles.sol(xx)) / span

        ldot = (b.value - a.value) / span
        if abs(ldot) * h > dl_max:
            h = dl_max / abs(ldot)
        guess = yb + h * ydot(xb)
        lg = b.value + h * ldot
        t_step = time.perf_counter()
        res, lam = _step(scene, param, ybar, ydot, b.value, ldot, h, w, c_lam, xb, guess, lg, opt)
        if res is None:
            h *= 0.5
            if h < 1e-4 * ds:
                br.stop_reason = f"the step fell below 1e-4 of the first; last failure: {lam}"
                break
            continue
        sol = _as_solution(scene, param, res, lam, opt, t_step)
        if sol.status != "converged":
            br.stop_reason = f"the branch reached the static bed at {param} = {lam:.6g}"
            break
        if not lo <= lam <= hi:
            end = hi if lam > hi else lo
            last = warm_solve(b.solution, scene_at(scene, param, end), opt)
            if last.status == "converged":
                d = _diff(b.solution, last, xb)
                s_end = b.s + math.sqrt(float(np.mean(np.sum(w[:, None] * d**2, axis=0))) + c_lam * (end - b.value)**2)
                br.points.append(BranchPoint(end, s_end, last))
                br.stop_reason = f"the branch reached the end of the range, {param} = {end:g}"
            else:
                br.stop_reason = (f"the branch left the range at {param} = {lam:.6g}; the state at {end:g} "
                                  f"did not converge from the last point ({last.status})")
            break
        br.points.append(BranchPoint(lam, b.s + h, sol))
        h = min(h * GROW, ds_max)
        _mark_fold(br, scene, param, opt, w, c_lam, fold_refine)
        last = br.points[-STALL_POINTS:]
        if len(last) == STALL_POINTS and not any(q.fold for q in last) and \
                abs(last[-1].value - last[0].value) < STALL_SHARE * (hi - lo):
            br.stop_reason = (f"the branch approaches {param} = {lam:.6g} while its state keeps changing (over "
                              f"the last {STALL_POINTS} points {param} moved {abs(last[-1].value - last[0].value):.2g}, "
                              f"the flow rate went from {last[0].solution.state.flow_rate:.4g} to "
                              f"{sol.state.flow_rate:.4g}): the state grows without bound there")
            break
    else:
        br.stop_reason = f"max_points = {max_points} reached"
    br.wall_time_s = time.perf_counter() - t0
    return br


def _vertex(pts):
    """Vertex (s*, lambda*) of the parabola lambda(s) through three branch points."""
    s = np.array([p.s for p in pts])
    v = np.array([p.value for p in pts])
    c2, c1, c0 = np.polyfit(s - s[1], v, 2)
    if c2 == 0:
        return math.nan, math.nan
    ss = -c1 / (2 * c2)
    return ss + s[1], c0 - c1**2 / (4 * c2)


def _mark_fold(br: Branch, scene, param, opt, w, c_lam, refine):
    if len(br.points) < 3:
        return
    p0, p1, p2 = br.points[-3:]
    if (p1.value - p0.value) * (p2.value - p1.value) >= 0:
        return
    p1.fold = True
    s_star, v_star = _vertex([p0, p1, p2])
    acc = math.nan
    if refine:
        # redo the turn from p0 with a quarter of the step, three points, new vertex
        fine = [p0]
        a, b = br.points[-4] if len(br.points) >= 4 else p0, p0
        h = (p1.s - p0.s) / 4
        prev = a
        cur = b
        for _ in range(8):
            span = cur.s - prev.s
            if span <= 0:
                break

            def ybar(xx, cur=cur):
                return cur.solution.profiles.sol(xx)

            def ydot(xx, prev=prev, cur=cur, span=span):
                return (cur.solution.profiles.sol(xx) - prev.solution.profiles.sol(xx)) / span

            ldot = (cur.value - prev.value) / span
            xb = cur.solution.s
            t_step = time.perf_counter()
            res, lam = _step(scene, param, ybar, ydot, cur.value, ldot, h, w, c_lam, xb,
                             cur.solution.profiles.sol(xb) + h * ydot(xb), cur.value + h * ldot, opt)
            if res is None:
                break
            nxt = BranchPoint(lam, cur.s + h, _as_solution(scene, param, res, lam, opt, t_step))
            fine.append(nxt)
            prev, cur = cur, nxt
            if len(fine) >= 3 and (fine[-2].value - fine[-3].value) * (fine[-1].value - fine[-2].value) < 0:
                s2, v2 = _vertex(fine[-3:])
                acc = abs(v2 - v_star)
                v_star = v2
                break
    sol = p1.solution
    br.folds.append(dict(value=v_star, accuracy=acc, index=len(br.points) - 2, verdict=sol.verdict,
                         **{f: getattr(sol.state, f) for f in BRANCH_FIELDS}))
    if refine and len(fine) > 1:
        near = min(fine[1:], key=lambda q: abs(q.value - v_star))
        if near.solution.status == "converged":
            br.fold_rows.append(BranchPoint(near.value, near.s, near.solution, fold=True))


def follow_both(start: Solution, param: str, lo: float, hi: float, max_points: int = MAX_POINTS,
                options: SolverOptions | None = None, step_fraction: float = 0.01) -> Branch:
    """Follow the branch through ``start`` in both directions and join the two halves.

    Points are ordered by arclength, from the end reached going down in ``param`` first
    (its arclengths negative) to the end reached going up.
    """
    step = step_fraction * (hi - lo)
    down = follow(start, param, lo, hi, first_step=-step, max_points=max_points, options=options)
    up = follow(start, param, lo, hi, first_step=step, max_points=max_points, options=options)
    br = Branch(param=param)
    for p in reversed(down.points[1:]):
        br.points.append(BranchPoint(p.value, -p.s, p.solution, p.fold))
    br.points.extend(up.points)
    n_down = len(down.points) - 1
    for f in down.folds:
        br.folds.append({**f, "index": n_down - f["index"]})
    for f in up.folds:
        br.folds.append({**f, "index": n_down + f["index"]})
    br.fold_rows = [BranchPoint(p.value, -p.s, p.solution, True) for p in down.fold_rows] + list(up.fold_rows)
    br.stop_reason = f"going down: {down.stop_reason}; going up: {up.stop_reason}"
    br.wall_time_s = down.wall_time_s + up.wall_time_s
    return br
