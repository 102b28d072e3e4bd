"""The result of one solve, and the balance checks recomputed from its profiles.

Every field is non-dimensional as in (26): eta = y/d; u, w in (dg)^1/2 (w = k^1/2);
N, S in rho_0 d g; K in rho_0 (dg)^3/2; production S du/deta and dissipation eps_hat
in rho_0 (dg)^3/2 / d; holdup and heights in d; flow rate int nu u d(eta) in d (dg)^1/2.

The balances are computed from the state profiles (their splines and spline
derivatives) and the constitutive laws (30)-(33), not from the right-hand side the
solver integrated, so they check the solution rather than restate it.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from dataclasses import fields as dc_fields

import numpy as np

from ..model import NU_M, nu_z_from_phi
from .problem import Problem

#: surface volume fractions at which the height H(nu_s) is reported; 1e-2 is the headline
SURFACE_NUS = (1e-2, 1e-3, 1e-4)
#: Gauss-Legendre points per mesh interval for the integrals of the diagnostics: exact for
#: polynomials of degree 11, beyond the collocation spline's (cubic in each interval).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)


def nu_key(nu_s) -> str:
    """The one text of a surface nu as a key: ``%g`` of it as a float, six significant digits.

    ``1e-2``, ``0.01``, ``"0.01"`` and ``0.010000000000000002`` (a round-off away) are all
    ``"0.01"``: the keys of SURFACE_NUS are decades apart, so quantising to six digits never
    merges two of them and never misses one by round-off.  The summaries (summary.json, the
    CSVs' ``height_0.01``) and the saved records use the same text.

    Raises
    ------
    KeyError
        ``nu_s`` is not a number (a mapping's lookup then misses, as for any unknown key).
    """
    if isinstance(nu_s, bool):
        raise KeyError(nu_s)
    try:
        return f"{float(nu_s):g}"
    except (TypeError, ValueError):
        raise KeyError(nu_s) from None


class ByNu(Mapping):
    """A read-only mapping keyed by a surface nu through :func:`nu_key` (``1e-3``, ``0.001`` and
    ``"0.001"`` are the same key).  Iterates over the surface nus as floats, in the order given.

    Raises
    ------
    ValueError
        Two keys given are the same surface nu.
    """

    def __init__(self, values):
        self._d = {}
        for k, v in values.items():
            key = nu_key(k)
            if key in self._d:
                raise ValueError(f"surface nu = {k!r} is given twice (as {self._d[key][0]!r} too); allowed: "
                                 "distinct surface nus")
            self._d[key] = (float(k), v)

    def __getitem__(self, k):
        return self._d[nu_key(k)][1]

    def __iter__(self):
        return (k for k, _ in self._d.values())

    def __len__(self):
        return len(self._d)

    def __repr__(self):
        return "{" + ", ".join(f"{k:g}: {v:.6g}" for k, v in self._d.values()) + "}"


class Profiles:
    """Smooth access to a solved profile in the solver's independent variable s.

    Wraps the collocation spline (scipy's PPoly) for either formulation and exposes
    eta(s), u(s), phi(s), q(s), N(s) and their s-derivatives.
    """

    def __init__(self, P: Problem, formulation: str, sol, s_nodes):
        self.P = P
        self.formulation = formulation
        self.sol = sol
        self.dsol = sol.derivative()
        self.s = np.asarray(s_nodes)

    def states(self, s):
        y = self.sol(s)
        dy = self.dsol(s)
        if self.formulation == "overburden":
            eta, deta = y[0], dy[0]
            N = self.P.N0 * np.exp(-np.asarray(s))
        else:
            eta, deta = np.asarray(s, dtype=float), np.ones_like(np.asarray(s, dtype=float))
            N = np.exp(y[0])
        return dict(eta=eta, deta=deta, u=y[1], du=dy[1], phi=y[2], q=y[3], N=N)

    def node_states(self) -> dict:
        """``states(s)`` at the mesh nodes: evaluated once, a copy handed out each call (the
        diagnostics and the classifier both read them)."""
        kept = self.__dict__.setdefault("_kept", {})
        if "nodes" not in kept:
            kept["nodes"] = self.states(self.s)
        return {k: v.copy() for k, v in kept["nodes"].items()}

    def gauss_states(self):
        """(points, weights, states there) of ``gauss()`` over the whole mesh: evaluated once, copies
        handed out each call."""
        kept = self.__dict__.setdefault("_kept", {})
        if "gauss" not in kept:
            pts, wts = self.gauss()
            kept["gauss"] = (pts, wts, self.states(pts))
        pts, wts, st = kept["gauss"]
        return pts.copy(), wts.copy(), {k: v.copy() for k, v in st.items()}

    def gauss(self, a=None, b=None):
        """Gauss-Legendre points and weights (6 per mesh interval) on [a, b] in s."""
        s = self.s
        if a is not None or b is not None:
            a = s[0] if a is None else a
            b = s[-1] if b is None else b
            inner = s[(s > a) & (s < b)]
            s = np.concatenate([[a], inner, [b]])
        lo, hi = s[:-1], s[1:]
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        pts = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
        wts = (half[:, None] * _GL_W[None, :]).ravel()
        return pts, wts


@dataclass(frozen=True)
class FlowScalars:
    """The numbers of one steady state that every way of finding it gives: collocation
    (:class:`StateScalars`) and the census (:class:`bvp_chute.solve.census.CensusState`).

    Attributes
    ----------
    holdup : float
        m = int nu d(eta), in d.
    slip_velocity, surface_velocity : float
        u at the wall (49) and at the top of the layer, in (dg)^1/2.
    flow_rate : float
        int nu u d(eta) (the tail above the domain included), in d (dg)^1/2.
    wall_nu, wall_w, max_nu : float
    height, mean_nu : dict
        H(nu_s) in d, and the mean (1/H) int_0^H nu d(eta), keyed by nu_s in SURFACE_NUS.
    regime : str
        "dense" (max nu >= 0.3) or "dilute"; which of several steady states this is.
    """

    holdup: float
    slip_velocity: float
    surface_velocity: float
    flow_rate: float
    wall_nu: float
    wall_w: float
    max_nu: float
    height: dict
    mean_nu: dict
    regime: str

    def __post_init__(self):
        for name in BY_NU_FIELDS:
            object.__setattr__(self, name, ByNu(getattr(self, name)))


#: The flow scalars' names, in order: the one list the records of a state (``StateRecord``, the
#: saved ``Profile``) and the summaries take theirs from.
FLOW_FIELDS = tuple(f.name for f in dc_fields(FlowScalars))
#: The flow scalars keyed by surface nu (:class:`ByNu`).
BY_NU_FIELDS = tuple(f.name for f in dc_fields(FlowScalars) if f.type == "dict")


def flow_numbers(state) -> dict:
    """{name: value} of the flow scalars (:data:`FLOW_FIELDS`) of any record that has them."""
    return {name: getattr(state, name) for name in FLOW_FIELDS}


def no_flow_numbers() -> dict:
    """The flow scalars of no state: NaN numbers, NaN heights and means at every SURFACE_NUS, regime ""."""
    def none(f):
        if f.type == "str":
            return ""
        return ByNu({k: math.nan for k in SURFACE_NUS}) if f.type == "dict" else math.nan
    return {f.name: none(f) for f in dc_fields(FlowScalars)}


@dataclass(frozen=True)
class StateScalars(FlowScalars):
    """The scalars of one converged steady state, whether or not it is accepted as a flow: those of
    :class:`FlowScalars` and the collocation's own checks.

    A :class:`Solution` exposes them as attributes only when it is a success (a flowing
    state); otherwise its attributes are NaN and these numbers are its ``candidate``.

    Attributes
    ----------
    max_rms_residual : float
        Largest relative RMS collocation residual reported by solve_bvp.
    mass_balance_error, momentum_balance_error, energy_balance_error : float
        Relative errors of int nu d(eta) = holdup, S/N = tan(alpha) (S from (31) and the
        u profile, N from the nu profile), and wall supply S u_w minus wall dissipation D
        = int (eps - S du/deta) d(eta) + K_top.
    wall_supply, wall_dissipation : float
        S_w u_w and the wall's dissipation D_w = S_w u_w - K_w ((3/2) C_w N_w w_w for the bumpy
        wall), in rho_0 (dg)^3/2.
    """

    max_rms_residual: float
    mass_balance_error: float
    momentum_balance_error: float
    energy_balance_error: float
    wall_supply: float
    wall_dissipation: float

    def summary(self) -> dict:
        """JSON-ready: non-finite numbers as None, dicts keyed by :func:`nu_key`."""
        out = {}
        for f in dc_fields(self):
            v = getattr(self, f.name)
            out[f.name] = ({nu_key(k): _finite(x) for k, x in v.items()} if isinstance(v, Mapping)
                           else v if isinstance(v, str) else _finite(v))
        return out


#: The flow scalars a Solution exposes (NaN unless it is a success), in the order of StateScalars.
STATE_FIELDS = tuple(f.name for f in dc_fields(StateScalars) if f.name != "holdup")
#: Regime threshold: a state whose max nu reaches this is "dense".  A label for telling the
#: states of one scene apart (figure 10 has one of each), not a physical class.
DENSE_NU = 0.3


def _finite(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


@dataclass(frozen=True)
class Solution:
    """One steady profile, or the record of a failed attempt.

    Node fields are arrays over the collocation nodes, wall first (eta increasing).  They
    are filled for a converged state (flowing or not: a plug or a nonphysical state keeps its
    profile so that it can be looked at) and empty for a failure.  The flow scalars
    (``slip_velocity``, ``flow_rate``, ``height``, ...; see :class:`StateScalars`) are
    attributes only of a success; otherwise they are NaN and ``candidate`` holds the numbers
    of the converged but rejected state, or of the last state a failed continuation reached.
    Drawing and saving a Solution are functions of the io layer, which sits above this one:
    ``bvp_chute.plot_solution(sol, path)`` and ``bvp_chute.save_solution(sol, out_dir)``.

    Attributes
    ----------
    status : str
        "converged", "not_converged", "static_bed", "continuation_failed" or "time_budget"
        (``SolverOptions.time_budget`` or ``attempt_seconds`` spent); a sweep also records
        "not_attempted" for the values past the end of its branch.
    success : bool
        True only for a converged state whose admissibility is "flowing".
    message : str
        What happened, including the reason for a failure or a rejection.
    eta, u, nu, w, N, S, K, production, dissipation : ndarray
        Height eta = y/d; velocity u/(dg)^1/2; volume fraction; w = (k/dg)^1/2;
        normal and shear stress (25) over rho_0 d g; energy flux (33) over rho_0 (dg)^3/2;
        S du/deta and eps_hat (32) over rho_0 (dg)^3/2/d.
    s : ndarray
        The solver's independent variable at the nodes: x = ln(N0/N) (overburden) or eta.
    holdup : float
        m = int nu d(eta), in d (NaN for a failed height-targeted solve).
    state : StateScalars or None
        The scalars of the converged state at ``holdup`` (None for a failure).
    admissibility : Admissibility or None
        The physical class of the converged state and the numbers behind it
        (:mod:`bvp_chute.solve.admissibility`); None for a failure.
    candidate : StateScalars or None
        For an unsuccessful solve: the rejected state's scalars, or those of the last state
        a failed continuation reached (at its own ``holdup``).
    nodes : int
    guess : str
        Name of the initial guess (or "continuation ...") that led here.
    attempts : tuple
        (guess, status, message) for every attempt made.
    continuation : tuple
        (parameter, value, status) for every continuation step taken.
    formulation, variant : str
    x_top : float
        Truncation of the overburden coordinate, ln(N0/N_top).
    wall_time_s : float
    last_iterate : tuple or None
        (s, y) of the last iterate when the solve failed.
    census : dict or None
        When the census found this state (:mod:`bvp_chute.solve.census`): how many steady states the
        scene has at this holdup or height, by class, which one this is, the census's statement of
        what it showed and how to list them all (``states``, ``by_class``, ``this``, ``certificate``,
        ``how``).
    """

    status: str
    success: bool
    message: str
    scene: object
    formulation: str
    variant: str
    holdup: float
    alpha_deg: float
    eta: np.ndarray
    u: np.ndarray
    nu: np.ndarray
    w: np.ndarray
    N: np.ndarray
    S: np.ndarray
    K: np.ndarray
    production: np.ndarray
    dissipation: np.ndarray
    s: np.ndarray
    nodes: int
    guess: str
    attempts: tuple
    continuation: tuple
    x_top: float
    wall_time_s: float
    state: StateScalars | None = None
    admissibility: object = None
    candidate: StateScalars | None = None
    last_iterate: tuple | None = None
    profiles: Profiles | None = field(default=None, repr=False, compare=False)
    census: dict | None = field(default=None, compare=False)

    def _flow(self, name):
        if self.success and self.state is not None:
            return getattr(self.state, name)
        if name in BY_NU_FIELDS:
            return ByNu({k: math.nan for k in SURFACE_NUS})
        return "none" if name == "regime" else math.nan

    slip_velocity = property(lambda self: self._flow("slip_velocity"), doc="u at the wall (49), (dg)^1/2")
    surface_velocity = property(lambda self: self._flow("surface_velocity"), doc="u at the top, (dg)^1/2")
    flow_rate = property(lambda self: self._flow("flow_rate"), doc="int nu u d(eta), d (dg)^1/2")
    wall_nu = property(lambda self: self._flow("wall_nu"))
    wall_w = property(lambda self: self._flow("wall_w"))
    max_nu = property(lambda self: self._flow("max_nu"))
    height = property(lambda self: self._flow("height"), doc="H(nu_s) in d, keyed by nu_s")
    mean_nu = property(lambda self: self._flow("mean_nu"), doc="mean nu over [0, H(nu_s)], keyed by nu_s")
    regime = property(lambda self: self._flow("regime"), doc="'dense', 'dilute' or 'none'")
    max_rms_residual = property(lambda self: self._flow("max_rms_residual"))
    mass_balance_error = property(lambda self: self._flow("mass_balance_error"))
    momentum_balance_error = property(lambda self: self._flow("momentum_balance_error"))
    energy_balance_error = property(lambda self: self._flow("energy_balance_error"))
    wall_supply = property(lambda self: self._flow("wall_supply"))
    wall_dissipation = property(lambda self: self._flow("wall_dissipation"))

    @property
    def verdict(self) -> str | None:
        """The admissibility class of the converged state ("flowing", "plug", "nonphysical"), or None."""
        return None if self.admissibility is None else self.admissibility.verdict

    def __repr__(self):
        sc = self.scene
        head = f"Solution({sc.name!r}, {sc.model.label}, status={self.status!r}"
        if self.state is None:
            return head + f", success=False: {self.message[:80]!r})"
        st = self.state
        return (head + f", {self.verdict}, success={self.success}, {st.regime}, holdup={st.holdup:.6g}, "
                f"slip={st.slip_velocity:.6g}, H(1e-2)={st.height[1e-2]:.6g}, nodes={self.nodes})")

    def __call__(self, eta):
        """Fields at heights ``eta`` (array): dict of u, nu, w, N, S, K, production, dissipation.

        ``eta`` must lie in the computed domain [0, eta[-1]] (to 1e-9 of its length): above
        it only the tail of e^-x_top of the material is left, and the solution says nothing
        there; outside, a ValueError says so.
        """
        if self.profiles is None:
            raise ValueError(f"no profile to interpolate: the solve ended with status {self.status!r}")
        e = np.asarray(eta, dtype=float)
        lo, hi = float(self.eta[0]), float(self.eta[-1])
        tol = 1e-9 * (hi - lo)
        if e.size and (np.min(e) < lo - tol or np.max(e) > hi + tol or not np.all(np.isfinite(e))):
            raise ValueError(f"eta = {e.min():.6g}..{e.max():.6g} is outside the computed domain; allowed: "
                             f"{lo:g} <= eta <= {hi:.6g}")
        return profile_at(self.profiles, np.clip(e, lo, hi))

    def summary(self) -> dict:
        """The scalars as a JSON-ready dict (the CLI's summary.json).

        The flow scalars are filled only for a success; otherwise they are None and the
        numbers of the rejected or last-reached state are under ``candidate``.
        """
        flow = self.state.summary() if (self.success and self.state is not None) else \
            {f: ({nu_key(k): None for k in SURFACE_NUS} if f in BY_NU_FIELDS else None)
             for f in STATE_FIELDS}
        adm = self.admissibility
        cand = self.candidate if self.candidate is not None else (self.state if not self.success else None)
        return {
            "status": self.status, "success": self.success, "message": self.message,
            "holdup": _finite(self.holdup), "alpha_deg": _finite(self.alpha_deg),
            **{k: v for k, v in flow.items() if k != "holdup"},
            "admissibility": None if adm is None else adm.verdict,
            "admissibility_reasons": [] if adm is None else list(adm.reasons),
            "admissibility_numbers": None if adm is None else adm.numbers(),
            "candidate": None if cand is None else cand.summary(),
            "nodes": int(self.nodes), "wall_time_s": _finite(self.wall_time_s),
            "guess": self.guess, "variant": self.variant, "formulation": self.formulation,
            "reading": self.scene.model.label,
            **({"census": self.census} if self.census is not None else {}),
        }


#: The node fields of a Solution (its arrays over the nodes, wall first), in order: profile.csv's
#: columns and the reproduction's saved profiles.  ``s``, the solver's own variable, is not one.
NODE_FIELDS = tuple(f.name for f in dc_fields(Solution) if f.type == "np.ndarray" and f.name != "s")

_EMPTY = np.array([])


def failure(*, status: str, message: str, scene, formulation: str, variant: str, alpha_deg: float,
            guess: str, attempts=(), continuation=(), x_top: float = math.nan, wall_time_s: float = math.nan,
            holdup: float = math.nan, nodes: int = 0, last_iterate=None,
            candidate: StateScalars | None = None) -> Solution:
    """A Solution that records a failure: no profile, no flow numbers, the reason in ``message``.

    ``candidate`` keeps the scalars of the last state reached (for example by a height
    target's continuation, at its own holdup), never as flow numbers of this solve.
    """
    return Solution(status=status, success=False, message=message, scene=scene, formulation=formulation,
                    variant=variant, holdup=holdup, alpha_deg=alpha_deg, eta=_EMPTY, u=_EMPTY, nu=_EMPTY,
                    w=_EMPTY, N=_EMPTY, S=_EMPTY, K=_EMPTY, production=_EMPTY, dissipation=_EMPTY, s=_EMPTY,
                    nodes=nodes, guess=guess, attempts=tuple(attempts), continuation=tuple(continuation),
                    x_top=x_top, wall_time_s=wall_time_s, candidate=candidate, last_iterate=last_iterate)


def failed_from(sol: Solution, status: str, message: str, **changes) -> Solution:
    """``sol`` turned into a failure record: its state, if any, kept only as the candidate."""
    return failure(status=status, message=message, scene=changes.pop("scene", sol.scene),
                   formulation=sol.formulation, variant=sol.variant, alpha_deg=sol.alpha_deg,
                   guess=changes.pop("guess", sol.guess), attempts=changes.pop("attempts", sol.attempts),
                   continuation=changes.pop("continuation", sol.continuation), x_top=sol.x_top,
                   wall_time_s=changes.pop("wall_time_s", sol.wall_time_s),
                   holdup=changes.pop("holdup", math.nan), nodes=sol.nodes, last_iterate=sol.last_iterate,
                   candidate=sol.state if sol.state is not None else sol.candidate, **changes)


def profile_at(pr: Profiles, eta: np.ndarray) -> dict:
    """Invert eta(s) (monotone) and evaluate every field at the requested heights."""
    P = pr.P
    if pr.formulation == "overburden":
        sd = np.linspace(pr.s[0], pr.s[-1], 4 * pr.s.size)
        st = pr.states(sd)
        s = np.interp(eta, st["eta"], sd)
        for _ in range(3):       # Newton on eta(s) = eta with the spline derivative
            st = pr.states(s)
            s = np.clip(s - (st["eta"] - eta) / st["deta"], pr.s[0], pr.s[-1])
    else:
        s = np.clip(eta, pr.s[0], pr.s[-1])
    return fields(P, pr.states(s))


def fields(P: Problem, st: dict, coefficients=None) -> dict:
    """Physical fields from states via (30)-(33) and the generated local rates (``coefficients``:
    ``P.coefficients(st["phi"])`` if the caller has it)."""
    nu, z, c = P.coefficients(st["phi"]) if coefficients is None else coefficients
    N = st["N"]
    w = np.sqrt(N / c["G"])
    rates = P.local_rates(nu, z, w, st["q"])   # (29), (31)-(33) via (52)
    return dict(eta=st["eta"], u=st["u"], nu=nu, w=w, N=N, S=P.tan_a * N, K=st["q"] * N,
                production=rates[5], dissipation=rates[6])


def crossing_height(pr: Profiles, nu_s: float, node_states: dict | None = None):
    """(s*, eta*) where nu last falls to nu_s, or (nan, nan) if it does not within the domain
    (``node_states``: ``pr.states(pr.s)`` if the caller has it)."""
    st = pr.states(pr.s) if node_states is None else node_states
    nu, _ = nu_z_from_phi(st["phi"])
    above = np.nonzero(nu >= nu_s)[0]
    if above.size == 0 or above[-1] == nu.size - 1:
        return math.nan, math.nan
    i = above[-1]
    phi_s = math.log(nu_s / (NU_M - nu_s))
    s_star = _cubic_crossing(pr, i, phi_s)
    if s_star is None:
        from scipy.optimize import brentq     # here, not at import: a census imports no SciPy
        s_star = brentq(lambda s: float(pr.sol(s)[2]) - phi_s, pr.s[i], pr.s[i + 1], xtol=1e-14)
    return s_star, float(pr.states(np.array([s_star]))["eta"][0])


def _cubic_crossing(pr: Profiles, i: int, phi_s: float):
    """Where phi = phi_s in mesh interval i, from the collocation spline's own cubic there (solve_bvp's
    ``sol`` is a PPoly with the mesh as its breakpoints): the last real root in the interval, refined
    by two Newton steps on the cubic; None if the spline is not of that form or no root is found (the
    caller then brackets the root on the spline)."""
    sol = pr.sol
    c, x = getattr(sol, "c", None), getattr(sol, "x", None)
    if c is None or x is None or c.ndim != 3 or c.shape[0] != 4 or x.size != pr.s.size or \
            not np.array_equal(x, pr.s):
        return None
    a3, a2, a1, a0 = (float(v) for v in c[:, i, 2])
    a0 -= phi_s
    h = float(x[i + 1] - x[i])
    roots = np.roots([a3, a2, a1, a0]) if a3 != 0 or a2 != 0 else np.roots([a1, a0])
    t = [float(r.real) for r in np.atleast_1d(roots) if abs(r.imag) <= 1e-9 * max(1.0, abs(r))]
    t = [v for v in t if -1e-12 * h <= v <= h * (1 + 1e-12)]
    if not t:
        return None
    r = max(t)
    for _ in range(2):
        d = (3 * a3 * r + 2 * a2) * r + a1
        if d != 0:
            r -= (((a3 * r + a2) * r + a1) * r + a0) / d
    return float(x[i] + min(max(r, 0.0), h))


def diagnostics(pr: Profiles) -> dict:
    """Scalars and balance errors recomputed from the profiles (see module docstring)."""
    P = pr.P
    sn = pr.node_states()
    node_c = P.coefficients(sn["phi"])
    nodes = fields(P, sn, node_c)
    pts, wts, st = pr.gauss_states()
    nu, z, c = P.values(st["phi"])         # the balances need no derivative of a coefficient
    deta = st["deta"]
    top = {k: v[-1:] for k, v in sn.items()}         # the free-surface end of the domain
    N_top = float(top["N"][0])
    u_top = float(top["u"][0])
    # mass: int nu d(eta) over the domain + the tail above it, N_top/cos(alpha) by (27)
    mass = float(np.sum(nu * deta * wts)) + N_top / P.cos_a
    mass_err = abs(mass - P.holdup) / P.holdup
    # momentum: N from the nu profile alone (27), S from (31) with the u profile
    per_interval = (nu * deta * wts).reshape(-1, _GL_X.size).sum(axis=1)
    above = np.concatenate([np.cumsum(per_interval[::-1])[::-1], [0.0]])
    N_prof = P.cos_a * above + N_top
    nun, zn, cn = node_c
    w_prof = np.sqrt(N_prof / cn["G"])
    dudeta = sn["du"] / sn["deta"] * P.shear_factor(cn)      # (38)'s shear rate, whichever u follows
    S_prof = cn["F1"] * w_prof * dudeta
    mom_err = float(np.max(np.abs(S_prof / N_prof - P.tan_a)) / P.tan_a)
    # energy: wall supply - wall dissipation - K_top = int (eps - S du/deta) d(eta)
    w = np.sqrt(st["N"] / c["G"])
    dud = st["du"] / deta * P.shear_factor(c)
    prod = c["F1"] * w * dud**2                 # S du/deta with S from (31)
    diss = st["N"] * w * c["F2"]                # (32)
    bulk = float(np.sum((diss - prod) * deta * wts))
    w_wall = float(nodes["w"][0])
    u_wall = float(nodes["u"][0])
    supply = P.tan_a * P.N0 * u_wall                               # S_w u_w, S_w = tan(alpha) N0 (52)
    # D = S_w u_w - K_w, (14), with the wall's energy condition ((50) for the bumpy wall)
    wall_diss = supply - P.N0 * float(P.energy_flux(u_wall, w_wall, float(sn["phi"][0])))
    K_top = float(top["q"][0]) * N_top
    scale = max(abs(supply), abs(wall_diss), float(np.sum(diss * deta * wts)), 1e-300)
    en_err = abs(supply - wall_diss - K_top - bulk) / scale
    flow = float(np.sum(nu * st["u"] * deta * wts)) + u_top * N_top / P.cos_a
    height, mean = {}, {}
    k = _GL_X.size
    for nu_s in SURFACE_NUS:
        s_star, H = crossing_height(pr, nu_s, sn)
        height[nu_s] = H
        if math.isfinite(H) and H > 0:
            # the Gauss points of [s_0, s*] (pr.gauss(None, s*)): those of every mesh interval below s*,
            # evaluated above already, and those of the part interval up to s*
            p2, w2 = pr.gauss(None, s_star)
            whole = p2.size - k
            s2 = pr.states(p2[whole:])
            phi2 = np.concatenate([st["phi"][:whole], s2["phi"]])
            deta2 = np.concatenate([deta[:whole], s2["deta"]])
            mean[nu_s] = float(np.sum(nu_z_from_phi(phi2)[0] * deta2 * w2)) / H
        else:
            mean[nu_s] = math.nan
    return dict(nodes_fields=nodes, mass_balance_error=mass_err, momentum_balance_error=mom_err,
                energy_balance_error=en_err, flow_rate=flow, height=height, mean_nu=mean,
                wall_supply=supply, wall_dissipation=wall_diss, slip_velocity=u_wall,
                surface_velocity=u_top, wall_nu=float(nodes["nu"][0]), wall_w=w_wall,
                max_nu=float(np.max(nodes["nu"])), N_top=N_top)
