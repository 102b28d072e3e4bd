"""One attempt: a single ``solve_bvp`` run from given states, and what came out of it.

An attempt is the unit every higher layer uses: the strategy (:mod:`bvp_chute.solve.strategy`)
tries attempts from several starts, continuation (:mod:`bvp_chute.solve.continuation`) makes
one per step from the previous profile, and studies make their own.  :func:`run` classifies
the numerical outcome (converged, not converged, static bed); :func:`to_solution` turns an
attempt into a :class:`~bvp_chute.solve.solution.Solution`, computing the diagnostics and the
physical class (:mod:`bvp_chute.solve.admissibility`) of a converged state.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..model import nu_z_from_phi
from .admissibility import classify
from .guess import GUESSES, height_from_overburden, overburden_guess
from .options import SolverOptions
from .problem import Problem
from .solution import DENSE_NU, Profiles, Solution, StateScalars, diagnostics, failure

#: An iterate is a static bed when the packing gap z = 1 - nu/nu_m is below this over more
#: than half of the layer: the trivial state nu -> nu_m, w -> 0 that every poor start can
#: fall into (a flowing dense layer keeps z >= 1e-8 almost everywhere; the plug class of
#: the admissibility module judges converged near-packed states).
STATIC_GAP = 1e-9
#: A converged profile is a (sliding) static bed when w at the mass median (N = N0/2) or at
#: the surface is below this, in units of (dg)^1/2: the bulk or the surface is frozen (a
#: saltation layer of scale height w^2 F0/cos(alpha) < 1e-6 d), whatever the wall slip.
FROZEN_W = 1e-3

_REASONS = {1: "the maximum number of mesh nodes was exceeded",
            2: "a singular Jacobian was encountered",
            3: "the solver could not satisfy the tolerance"}


class _StaticBed(Exception):
    """Raised from inside solve_bvp when an iterate has become a static bed (ends the run early)."""

    def __init__(self, s, y):
        super().__init__("static bed")
        self.s, self.y = s, y


class _OutOfTime(Exception):
    """Raised from inside solve_bvp when the attempt's or the solve's time budget is spent."""

    def __init__(self, s, y, which):
        super().__init__("out of time")
        self.s, self.y, self.which = s, y, which


#: z < STATIC_GAP exactly when phi > PHI_STATIC, since z = e^-phi / (1 + e^-phi): the check
#: on every rhs call is one comparison per node.
PHI_STATIC = math.log(1.0 / STATIC_GAP - 1.0)


def is_static(phi) -> bool:
    """True when more than half of the nodes are packed to within STATIC_GAP of nu_m."""
    return bool(np.count_nonzero(np.asarray(phi) > PHI_STATIC) * 2 > np.size(phi))


def _N(P: Problem, s, y, formulation):
    return P.N0 * np.exp(-np.asarray(s)) if formulation == "overburden" else np.exp(y[0])


def top_w(P: Problem, s, y, formulation) -> float:
    """w at the top of the domain: a flow ends in a hot, dilute saltation layer."""
    return float(P.w_from(_N(P, s, y, formulation)[-1], y[2, -1]))


def median_w(P: Problem, s, y, formulation) -> float:
    """w where half the holdup lies below (N = N0/2), from (30)."""
    N = _N(P, s, y, formulation)
    k = int(np.argmin(np.abs(N - 0.5 * P.N0)))
    return float(P.w_from(N[k], y[2, k]))


def frozen(P: Problem, s, y, formulation) -> bool:
    """A static bed, or frozen in the bulk or at the surface (``FROZEN_W``)."""
    return (is_static(y[2]) or median_w(P, s, y, formulation) < FROZEN_W
            or top_w(P, s, y, formulation) < FROZEN_W)


@dataclass
class Attempt:
    """The outcome of one ``solve_bvp`` run.

    Attributes
    ----------
    status : {"converged", "not_converged", "static_bed", "time_budget"}
    message : str
    s, y : ndarray
        Final mesh and states.
    res : object or None
        solve_bvp's result (``sol``, ``x``, ``rms_residuals``); None when the run was cut
        short at a static bed.
    rms : float
        Largest relative RMS collocation residual (converged runs).
    seconds : float
        Wall time of the run.
    """

    status: str
    message: str
    s: np.ndarray
    y: np.ndarray
    res: object = None
    rms: float = math.nan
    seconds: float = math.nan


def run(P: Problem, s, y, opt: SolverOptions, cold: bool = False, deadline: float | None = None) -> Attempt:
    """One solve_bvp run of ``opt.formulation`` from (s, y); classifies the numerical outcome.

    ``cold`` marks a start from an initial guess: its mesh is capped at
    ``opt.start_max_nodes`` instead of ``opt.max_nodes``.  The run stops with status
    "time_budget" after ``opt.attempt_seconds`` or at ``deadline`` (a ``time.perf_counter()``
    reading: the enclosing solve's budget), whichever comes first.

    Floating-point warnings are silenced for the solve_bvp run itself: a Newton iterate far
    from a solution can overflow the model and solve_bvp's own arithmetic on it; the outcome
    says so instead ("the iterates left the range where the model is defined").
    """
    t0 = time.perf_counter()
    form = opt.formulation
    rhs, jac, bc, bcj = P.functions(form)
    own = t0 + opt.attempt_seconds
    stop = own if deadline is None else min(own, deadline)

    def fun(x, yy):
        if yy.shape[1] > 1 and is_static(yy[2]):
            raise _StaticBed(x, yy)
        if time.perf_counter() > stop:
            raise _OutOfTime(x, yy, "attempt" if stop == own else "solve")
        return rhs(x, yy)

    analytic = opt.jacobian == "analytic"
    max_nodes = min(opt.start_max_nodes, opt.max_nodes) if cold else opt.max_nodes
    from scipy.integrate import solve_bvp        # here, not at import: a census imports no SciPy
    try:
        with np.errstate(all="ignore"):
            res = solve_bvp(fun, bc, s, y, fun_jac=jac if analytic else None, bc_jac=bcj if analytic else None,
                            tol=opt.tol, bc_tol=opt.tol, max_nodes=max_nodes)
    except _StaticBed as e:
        return Attempt("static_bed", "the iterates collapsed to the static bed (nu -> nu_m, w -> 0 over most "
                       "of the layer)", e.s, e.y, seconds=time.perf_counter() - t0)
    except _OutOfTime as e:
        what = (f"the attempt's time budget ({opt.attempt_seconds:g} s, SolverOptions.attempt_seconds)"
                if e.which == "attempt" else f"the solve's time budget ({opt.time_budget:g} s, "
                "SolverOptions.time_budget)")
        return Attempt("time_budget", f"stopped after {time.perf_counter() - t0:.1f} s: {what} was spent",
                       e.s, e.y, seconds=time.perf_counter() - t0)
    dt = time.perf_counter() - t0
    finite = bool(np.all(np.isfinite(res.y)))
    if res.status == 0 and finite:
        if frozen(P, res.x, res.y, form):
            wm, wt = median_w(P, res.x, res.y, form), top_w(P, res.x, res.y, form)
            return Attempt("static_bed", "converged to a static (possibly sliding) packed bed: w = "
                           f"{wm:.3g} at the mass median and {wt:.3g} at the surface (frozen below "
                           f"{FROZEN_W:g}), max nu = {float(nu_z_from_phi(res.y[2])[0].max()):.6g}; not a flow",
                           res.x, res.y, res, seconds=dt)
        return Attempt("converged", res.message, res.x, res.y, res, float(np.max(res.rms_residuals)), seconds=dt)
    reason = _REASONS.get(res.status, res.message)
    if res.status == 1 and max_nodes < opt.max_nodes:
        reason += f" ({max_nodes}, the cap of a cold start: SolverOptions.start_max_nodes)"
    if not finite:
        reason = "the iterates left the range where the model is defined (non-finite values)"
    return Attempt("not_converged", reason, res.x, res.y, res, seconds=dt)


def start(P: Problem, kind: str, opt: SolverOptions):
    """The mesh and states of the initial guess ``kind`` (``guess.GUESSES``) for ``opt.formulation``."""
    nu_c, wf = GUESSES[kind]
    x = np.linspace(0.0, opt.x_top, opt.initial_nodes)
    with np.errstate(over="ignore", under="ignore"):       # the bisection visits phi = +-45
        y = overburden_guess(P, x, nu_c, wf)
    if opt.formulation == "overburden":
        return x, y
    eta = np.linspace(0.0, float(y[0, -1]), opt.initial_nodes)
    return eta, height_from_overburden(P, x, y, eta)


def warm_states(P: Problem, sol: Solution, opt: SolverOptions):
    """Mesh and states of a converged solution as a start for ``P``, in ``opt.formulation``.

    Overburden -> height uses psi = ln N0 - x; height -> overburden uses x = ln(N0/N) at
    each node (the height solution's N(L) fixes the truncation).
    """
    if sol.status != "converged" or sol.profiles is None:
        raise ValueError(f"guess has status {sol.status!r}; a warm start needs a converged Solution")
    y = sol.profiles.sol(sol.s)
    if sol.formulation == opt.formulation:
        return sol.s, y
    if opt.formulation == "height":
        eta = y[0]
        out = y.copy()
        out[0] = np.log(P.N0) - sol.s
        return eta, out
    x = np.log(P.N0) - y[0]
    x = x - x[0]
    out = y.copy()
    out[0] = sol.s
    return x, out


def to_solution(P: Problem, att: Attempt, opt: SolverOptions, guess: str, attempts=(), continuation=(),
                t0: float | None = None) -> Solution:
    """The Solution of one attempt: a failure record, or a converged state with its class.

    ``t0`` (a ``time.perf_counter()`` reading) is when the work that led here began; the
    Solution's ``wall_time_s`` is measured from it (default: the attempt's own time).
    """
    sc = P.scene
    wall = (time.perf_counter() - t0) if t0 is not None else att.seconds
    common = dict(scene=sc, formulation=opt.formulation, variant=sc.model.variant, alpha_deg=sc.alpha_deg,
                  guess=guess, attempts=tuple(attempts), continuation=tuple(continuation), x_top=opt.x_top,
                  wall_time_s=wall)
    if att.status != "converged":
        return failure(status=att.status, message=att.message, holdup=P.holdup, nodes=int(np.size(att.s)),
                       last_iterate=(att.s, att.y), **common)
    pr = Profiles(P, opt.formulation, att.res.sol, att.res.x)
    d = diagnostics(pr)
    nf = d["nodes_fields"]
    state = StateScalars(holdup=P.holdup, slip_velocity=d["slip_velocity"],
                         surface_velocity=d["surface_velocity"], flow_rate=d["flow_rate"],
                         wall_nu=d["wall_nu"], wall_w=d["wall_w"], max_nu=d["max_nu"], height=d["height"],
                         mean_nu=d["mean_nu"], regime="dense" if d["max_nu"] >= DENSE_NU else "dilute",
                         max_rms_residual=att.rms, mass_balance_error=d["mass_balance_error"],
                         momentum_balance_error=d["momentum_balance_error"],
                         energy_balance_error=d["energy_balance_error"], wall_supply=d["wall_supply"],
                         wall_dissipation=d["wall_dissipation"])
    adm = classify(pr)
    message = att.message if adm.flowing else \
        f"converged to a {adm.verdict} state, not a flow: {'; '.join(adm.reasons)}"
    return Solution(status="converged", success=adm.flowing, message=message, holdup=P.holdup,
                    eta=nf["eta"], u=nf["u"], nu=nf["nu"], w=nf["w"], N=nf["N"], S=nf["S"], K=nf["K"],
                    production=nf["production"], dissipation=nf["dissipation"], s=att.res.x,
                    nodes=int(att.res.x.size), state=state, admissibility=adm, profiles=pr, **common)


__all__ = ["Attempt", "FROZEN_W", "STATIC_GAP", "frozen", "is_static", "run", "start", "to_solution",
           "warm_states"]
