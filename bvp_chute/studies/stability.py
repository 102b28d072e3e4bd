"""Linear stability of every steady state: which state a chute would show.

A steady state of the census (``bvp_chute.solve.census``) is converged again on a Chebyshev grid of
the unsteady balances in the mass coordinate (``bvp_chute.solve.unsteady``, generated from
``symbolic/unsteady.py``), and the balances linearised about it, B q_t = J q, are reduced to
q_t = A q on the differential unknowns (the four algebraic rows eliminated).  Its eigenvalues s are
the growth rates of small perturbations, in (g/d)^(1/2).

Two kinds of spectrum (see docs/derivation.md, "Stability"):

* **discrete eigenvalues**, whose values and eigenfunctions converge with the grid (spectrally): a
  state is unstable when one of them has a positive real part.  They are what ``growth_rate``,
  ``unstable_eigenvalues`` and ``stable`` report, each from the eigenvalues that agree to
  ``rtol`` between the grids of ``StabilityOptions.meshes`` (``leading.relative_change``);
* **the free surface's continuum**: the normal balance with the bulk rate term of (7) is a
  Kelvin-Voigt system (nu_t = nu^2 v_m, v_t = Pi_m, Pi = G w^2 + (4/3) F1 w nu v_m), whose essential
  spectrum is the range of the local relaxation rate of a density perturbation,
  s_loc(m) = -(3/4) nu G'(nu) w / F1(nu) <= 0 (G' > 0, F1 > 0).  It tends to 0 at the free surface
  (nu -> 0): perturbations confined to the dilute top decay ever more slowly, at no positive rate.  A
  grid samples it at its nodes, so these eigenvalues move with the grid (towards 0 as nodes approach
  m = 0) and are not reported as growth rates; ``essential_spectrum`` gives the interval, and every
  eigenvalue that does not converge is checked to lie in it (else ``status`` says unresolved).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..model import Scene
from ..solve.problem import Problem
from ..solve.unsteady import Columns, initial_from_solution, not_covered

#: the Chebyshev degrees by default: the growth rate must agree to rtol across the last two refinements
MESHES = (96, 128, 192)
#: the lighter grids ``chute solve`` and ``chute branch`` use for every state they write, and the agreement
#: they ask of the growth rate (a few per cent of the work of MESHES; figures 9-10's states agree to 3e-6 on
#: them, validation/results/stability_convergence.md)
LIGHT_MESHES = (32, 48, 64)
LIGHT_RTOL = 1e-5
#: an eigenvalue that changes by less than this (relative) over every refinement is discrete; the
#: continuum's grid eigenvalues move by O(1) (they sit near s_loc at the nodes, which move)
SEPARATION = 1e-3
#: the absolute resolution of an eigenvalue near 0, in (g/d)^(1/2): a change below ATOL counts as SEPARATION
#: relative (the continuum's grid eigenvalues near 0 move by amounts of their own size, far above it)
ATOL = 1e-10


@dataclass(frozen=True)
class StabilityOptions:
    """How a state's spectrum is computed.

    meshes : tuple of int
        Chebyshev degrees, increasing; an eigenvalue is converged when it changes by at most ``rtol``
        (relative) between each pair of consecutive grids.
    rtol : float
        Relative agreement of a converged eigenvalue across the refinements.
    keep : int
        How many converged eigenvalues (largest real part first) to report.
    """

    meshes: tuple = MESHES
    rtol: float = 1e-6
    keep: int = 8

    def __post_init__(self):
        ms = tuple(self.meshes)
        if len(ms) < 2 or any(not isinstance(n, (int, np.integer)) or not 8 <= n <= 2000 for n in ms) \
                or list(ms) != sorted(set(ms)):
            raise ValueError(f"meshes = {self.meshes!r} is not valid; allowed: two or more increasing integers "
                             "in [8, 2000]")
        if not (isinstance(self.rtol, (int, float)) and 0 < self.rtol < 1):
            raise ValueError(f"rtol = {self.rtol!r} is not valid; allowed: 0 < rtol < 1")
        if not (isinstance(self.keep, int) and 1 <= self.keep <= 200):
            raise ValueError(f"keep = {self.keep!r} is not valid; allowed: an integer in [1, 200]")


@dataclass(frozen=True)
class Mode:
    """An eigenpair on the finest grid: eigenvalue, its change over the last refinement, and the
    eigenfunction (fields nu, v, u, w at the nodes m, scaled so that its largest component is 1)."""

    eigenvalue: complex
    relative_change: float
    m: np.ndarray = field(repr=False)
    fields: dict = field(repr=False)


@dataclass(frozen=True)
class Stability:
    """The linear stability of one steady state.

    Attributes
    ----------
    status : str
        "converged" (the leading discrete eigenvalue agrees to ``rtol`` across the grids and every
        eigenvalue above it is discrete), "unresolved" (the leading one agrees only to ``SEPARATION``, as
        an eigenvalue inside the continuum's range can, or an eigenvalue above it moves with the grid and
        is not in the continuum: ``message`` says which), or "failed" (no steady state on a grid).
    message : str
    growth_rate : float
        Largest real part of the discrete eigenvalues, in (g/d)^(1/2) (NaN if failed).  For a stable
        state the spectrum's supremum is 0 all the same (the continuum), so this is the slowest
        decay of a perturbation that reaches below the dilute top, not of every perturbation.
    unstable_eigenvalues : int
        How many discrete eigenvalues have a positive real part (a complex pair counts two).
    stable : bool or None
        growth_rate < 0; None where that sign is not certain (an eigenvalue above the leading one is
        unresolved, or the leading one's real part is within ten times its grid change of 0).
    leading : Mode or None
        The eigenpair of ``growth_rate``.
    eigenvalues : tuple of complex
        The discrete eigenvalues, largest real part first (``StabilityOptions.keep`` of them).
    essential_spectrum : (float, float)
        [min, max] over the finest grid's nodes of s_loc(m) = -(3/4) nu G' w/F1 (the max -> 0 at the
        free surface).
    by_mesh : tuple
        (n, growth rate of that grid's eigenvalue nearest the leading one, grid steady state's slip).
    slip_difference : float
        |slip on the finest grid - the state's slip| / |slip|: how well the grid holds the state.
    """

    status: str
    message: str
    growth_rate: float
    unstable_eigenvalues: int
    stable: bool | None
    leading: Mode | None
    eigenvalues: tuple
    essential_spectrum: tuple
    by_mesh: tuple
    slip_difference: float
    options: StabilityOptions = field(repr=False, default_factory=StabilityOptions)

    def summary(self) -> dict:
        """JSON-ready fields (what ``chute stability --json`` prints per state)."""
        def f(v):
            return None if v is None or not math.isfinite(v) else float(v)

        def c(z):
            return [f(z.real), f(z.imag)]
        return {"growth_rate": f(self.growth_rate), "unstable_eigenvalues": int(self.unstable_eigenvalues),
                "stable": self.stable, "stability_status": self.status, "stability_message": self.message,
                "leading_eigenvalue": None if self.leading is None else c(self.leading.eigenvalue),
                "eigenvalues": [c(z) for z in self.eigenvalues],
                "essential_spectrum": [f(v) for v in self.essential_spectrum],
                "meshes": [{"n": int(n), "growth_rate": f(g), "slip_velocity": f(s)} for n, g, s in self.by_mesh],
                "slip_difference": f(self.slip_difference)}


def _failed(message, by_mesh=(), options=None):
    return Stability(status="failed", message=message, growth_rate=math.nan, unstable_eigenvalues=0, stable=None,
                     leading=None, eigenvalues=(), essential_spectrum=(math.nan, math.nan), by_mesh=tuple(by_mesh),
                     slip_difference=math.nan, options=options or StabilityOptions())


def local_relaxation(cols: Columns, y) -> np.ndarray:
    """s_loc(m) = -(3/4) nu G'(nu) w / F1(nu) at the nodes: the relaxation rate of a density perturbation
    held at one level by the bulk rate term of (7) (Kelvin-Voigt), the essential spectrum's points."""
    nu, _, _, w = cols.split(y)
    c = cols.P.coefficients_nu(nu)
    return -0.75 * nu * c["dG_dnu"] * w / c["F1"]


def _match(ref, other):
    """For each of ``ref``, the distance to the nearest of ``other``, relative to max(|ref|, ATOL / SEPARATION)
    (an eigenvalue crossing zero at a fold is as well resolved as any: its error is absolute)."""
    d = np.abs(ref[:, None] - other[None, :])
    return np.min(d, axis=1) / np.maximum(np.abs(ref), ATOL / SEPARATION)


def state_stability(scene: Scene, holdup: float, solution, slip: float | None = None,
                    options: StabilityOptions | None = None) -> Stability:
    """The linear stability of the steady state whose collocation profile is ``solution``.

    Parameters
    ----------
    scene : Scene
    holdup : float
        The state's holdup M.
    solution : Solution
        Its collocation profile (overburden formulation; e.g. ``CensusState.solution``), the start of
        Newton on each grid.
    slip : float, optional
        The state's slip, to report how well each grid holds it (default: the solution's).
    options : StabilityOptions, optional
    """
    opt = options or StabilityOptions()
    if solution is None or (getattr(solution, "profiles", None) is None and len(getattr(solution, "N", ())) < 2):
        return _failed("the state has no collocation profile to start from (census polish off or failed)", options=opt)
    P = Problem.from_scene(scene, holdup)
    if not_covered(scene.wall):
        return _failed(not_covered(scene.wall), options=opt)
    spectra, by_mesh, last = [], [], None
    for n in opt.meshes:
        cols = Columns(P, n)
        st = cols.steady(initial_from_solution(cols, solution))
        if not st.converged:
            return _failed(f"no steady state on the n = {n} grid from the census profile: {st.message}", by_mesh, opt)
        A, E = cols.reduced(st.y)
        want_vectors = n == opt.meshes[-1]
        if want_vectors:
            ev, V = sla.eig(A)
        else:
            ev, V = sla.eigvals(A), None
        ok = np.isfinite(ev)
        spectra.append(ev[ok])
        by_mesh.append([n, None, float(st.numbers()["slip_velocity"])])
        last = (cols, st, ev, V, E)
    cols, st, ev, V, E = last
    order = np.argsort(-ev.real)
    ev, V = ev[order], V[:, order]
    # convergence of each finest-grid eigenvalue over every refinement
    change = np.zeros(ev.size)
    chain = ev
    for coarse in reversed(spectra[:-1]):
        rel = _match(chain, coarse)
        change = np.maximum(change, rel)
        # follow the nearest partner down the chain
        chain = coarse[np.argmin(np.abs(chain[:, None] - coarse[None, :]), axis=1)]
    discrete = change <= SEPARATION
    s_loc = local_relaxation(cols, st.y)
    ess = (float(np.min(s_loc)), float(np.max(s_loc)))
    if not np.any(discrete):
        return _failed(f"no eigenvalue agrees to {SEPARATION:g} across the grids {opt.meshes}", by_mesh, opt)
    i0 = int(np.nonzero(discrete)[0][0])
    lead = ev[i0]
    for row, spec in zip(by_mesh, spectra):
        row[1] = float(spec[np.argmin(np.abs(spec - lead))].real)
    q = E @ V[:, i0]
    q = q / q[np.argmax(np.abs(q))]
    fields = dict(zip(("nu", "v", "u", "w"), (np.real_if_close(b) for b in cols.split(q))))
    mode = Mode(eigenvalue=complex(lead), relative_change=float(change[i0]), m=cols.m.copy(), fields=fields)
    disc_ev = ev[discrete]
    unstable = int(np.sum(disc_ev.real > 0))
    ref = solution.slip_velocity if slip is None else slip
    ref = float(ref) if ref is not None and math.isfinite(ref) else math.nan
    slip_diff = abs(by_mesh[-1][2] - ref) / abs(ref) if math.isfinite(ref) and ref != 0 else math.nan
    # an eigenvalue that moves with the grid is the continuum's only if it is real and in [min s_loc, 0]
    scale = max(abs(ess[0]), 1e-12)
    moving = ev[~discrete]
    in_ess = (np.abs(moving.imag) <= 1e-6 * scale) & (moving.real <= 0.0) & (moving.real >= ess[0] * (1 + 1e-6) - 1e-12)
    above = moving[~in_ess & (moving.real > lead.real)]
    moved = change[i0] * max(abs(lead), ATOL / SEPARATION)        # its absolute change over the grids
    sign_sure = abs(lead.real) > 10 * moved
    if above.size:
        z = above[np.argmax(above.real)]
        status, msg = "unresolved", (f"eigenvalue {z:.6g}, above the leading discrete one, moves by more than "
                                     f"{SEPARATION:g} across the grids {opt.meshes} and is not in the free surface's "
                                     f"continuum [{ess[0]:.4g}, {ess[1]:.3g}]: refine the grids")
    elif change[i0] > opt.rtol:
        status, msg = "unresolved", (f"the leading eigenvalue {lead:.9g} agrees only to {change[i0]:.1e} (rtol "
                                     f"{opt.rtol:g}) across the grids {opt.meshes}: it lies in the continuum's range "
                                     f"[{ess[0]:.4g}, 0], whose grid points it meets; its sign is "
                                     f"{'certain' if sign_sure else 'not certain'}")
    else:
        status = "converged"
        msg = (f"leading eigenvalue {lead.real:.9g}{'' if lead.imag == 0 else f' {lead.imag:+.6g}i'} agrees to "
               f"{change[i0]:.1e} across the grids {opt.meshes}; {unstable} eigenvalue(s) with a positive real part")
    n_cont = int(np.sum(in_ess))
    msg += (f"; {n_cont} grid eigenvalues in the free surface's continuum [{ess[0]:.4g}, {ess[1]:.3g}], "
            f"{int(moving.size - n_cont)} unresolved ones below the leading (Re <= {lead.real:.3g})" if not above.size
            else "")
    stable = bool(lead.real < 0) if sign_sure and not above.size else None
    return Stability(status=status, message=msg, growth_rate=float(lead.real), unstable_eigenvalues=unstable,
                     stable=stable, leading=mode,
                     eigenvalues=tuple(complex(z) for z in disc_ev[:opt.keep]), essential_spectrum=ess,
                     by_mesh=tuple(tuple(r) for r in by_mesh), slip_difference=slip_diff, options=opt)


def census_stability(census, options: StabilityOptions | None = None) -> list:
    """``[(state, Stability)]`` for every state of a :class:`~bvp_chute.solve.census.Census`."""
    return [(st, state_stability(census.scene, st.holdup, st.solution, st.slip_velocity, options))
            for st in census.states]


def solution_stability(sol, options: StabilityOptions | None = None) -> Stability:
    """The stability of a Solution of ``solve`` or of a branch point (a converged steady state, flowing or
    not), on ``LIGHT_MESHES`` with ``LIGHT_RTOL`` unless ``options`` say otherwise; ``failed`` with the reason when there is no
    converged state."""
    opt = options or StabilityOptions(meshes=LIGHT_MESHES, rtol=LIGHT_RTOL)
    if sol.status != "converged":
        return _failed(f"no steady state to linearise about (solve status {sol.status})", options=opt)
    return state_stability(sol.scene, sol.holdup, sol, sol.slip_velocity if sol.success else None, opt)


def branch_stability(branch, options: StabilityOptions | None = None) -> list:
    """Attach the stability of every point of a :class:`~bvp_chute.studies.branch.Branch` (its points and
    fold refinements: ``BranchPoint.stability``) and check the exchange of stability at each fold: the
    points nearest the fold on either side (in arclength) must differ in ``unstable_eigenvalues`` by an odd
    number.  Returns, per fold, dict(value, exchange: bool or None, counts: (before, after))."""
    pts = sorted(branch.points + branch.fold_rows, key=lambda q: q.s)
    for p in pts:
        p.stability = solution_stability(p.solution, options)
    out = []
    for f in branch.folds:
        # where the branch turns: its refined fold point nearest the fold's value (else the nearest point)
        cand = branch.fold_rows or pts
        s_f = min(cand, key=lambda q: abs(q.value - f["value"])).s
        sure = [q for q in pts if q.stability.stable is not None]
        before = [q for q in sure if q.s < s_f]
        after = [q for q in sure if q.s > s_f]
        if not before or not after:
            out.append({"value": f["value"], "exchange": None, "counts": None})
            continue
        a, b = before[-1].stability.unstable_eigenvalues, after[0].stability.unstable_eigenvalues
        out.append({"value": f["value"], "exchange": (abs(a - b) % 2 == 1), "counts": (a, b)})
    return out


__all__ = ["LIGHT_MESHES", "LIGHT_RTOL", "MESHES", "Mode", "Stability", "StabilityOptions", "branch_stability", "census_stability", "local_relaxation", "solution_stability",
           "state_stability"]
