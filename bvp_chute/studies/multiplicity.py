"""Every steady state of a scene: the census, or what a family of physically different starts reaches.

``find_all`` returns the census's states by default (:mod:`bvp_chute.solve.census`: decisive).
The family of starts below is the search that came before it, kept as ``method="starts"`` so that
the two can be compared:

The starts span the wall volume fraction nu_c (dilute 0.02 to near packing 0.63) and
the temperature scale (w0 x 0.3, 1, 3; see :mod:`bvp_chute.solve.guess`).  Each is a cold
start: its mesh is capped at ``SolverOptions.start_max_nodes`` and its time at
``attempt_seconds``.  Converged states
are deduplicated by their scalars: two are the same state when their flow rate, slip
velocity and maximum nu agree to ``rtol``.  Each keeps its physical class
(``Solution.verdict``: flowing, plug or nonphysical); only flowing ones are successes.  A
start that finds nothing is not evidence that nothing exists; the list is what was found.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..model import Scene
from ..solve.attempt import run, to_solution
from ..solve.census import census
from ..solve.guess import overburden_guess
from ..solve.options import SolverOptions
from ..solve.problem import Problem
from ..solve.solution import Solution
from .parallel import pmap

NU_STARTS = (0.02, 0.05, 0.12, 0.25, 0.4, 0.52, 0.6, 0.63)
W_FACTORS = (0.3, 1.0, 3.0)


def _same(a: Solution, b: Solution, rtol: float) -> bool:
    sa, sb = a.state, b.state
    return all(abs(getattr(sa, f) - getattr(sb, f)) <= rtol * max(abs(getattr(sa, f)), abs(getattr(sb, f)), 1e-12)
               for f in ("flow_rate", "slip_velocity", "max_nu"))


def _one_start(task):
    """One cold start of the search: (nu_c, w factor, Solution or None).  Top level: runs in workers."""
    P, opt, x, nu_c, wf = task
    t0 = time.perf_counter()
    with np.errstate(over="ignore", under="ignore"):       # the bisection visits phi = +-45
        y = overburden_guess(P, x, nu_c, wf)
    att = run(P, x, y, opt, cold=True)
    if att.status != "converged":
        return None
    return to_solution(P, att, opt, f"nu_c={nu_c:g}, w x {wf:g}", t0=t0)


METHODS = ("census", "starts")


def find_all(scene: Scene, options: SolverOptions | None = None, rtol: float = 1e-5,
             nu_starts=None, w_factors=None, executor=None, method: str = "census") -> list[Solution]:
    """The steady states of ``scene`` (holdup given), sorted by max nu.

    ``method="census"`` (the default): every steady state, from the census
    (:func:`bvp_chute.solve.census.census`), each polished by collocation; a state whose polish did
    not converge is left out here (the census result itself lists it, flagged).
    ``method="starts"``: the distinct converged states a family of cold collocation starts reaches
    (the search before the census, kept for comparison; what it does not find may still exist).

    Flowing states are successes; plugs, nonphysical and static states are returned too
    (``success`` False, ``verdict`` says which), so that a caller can report them; count flows with
    ``[s for s in find_all(...) if s.success]``.  ``executor`` (a :class:`concurrent.futures.Executor`;
    see :mod:`bvp_chute.studies.parallel`) runs the starts side by side; the result does not depend on
    it (the census runs in this process).
    """
    if scene.holdup is None:
        raise ValueError(f"scene {scene.name!r} gives a height; find_all needs a holdup")
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not valid; allowed: {', '.join(map(repr, METHODS))}")
    if method == "census" and (nu_starts is not None or w_factors is not None):
        raise ValueError("nu_starts and w_factors choose the starts of method='starts'; with method='census' "
                         "(the default) there are no starts: pass method='starts' to use them")
    nu_starts = NU_STARTS if nu_starts is None else nu_starts
    w_factors = W_FACTORS if w_factors is None else w_factors
    if method == "census":
        c = census(scene, solver=options)
        sols = []
        for k, st in enumerate(c.states, 1):
            if st.solution is not None and st.solution.status == "converged":
                sols.append(dataclasses.replace(st.solution, guess=f"census state {k} (w_top = {st.w_top:.6g})"))
        return sorted(sols, key=lambda s: s.state.max_nu)
    opt = dataclasses.replace(options or SolverOptions(), formulation="overburden", continuation=False)
    P = Problem.from_scene(scene)
    x = np.linspace(0.0, opt.x_top, opt.initial_nodes)
    tasks = [(P, opt, x, nu_c, wf) for nu_c in nu_starts for wf in w_factors]
    found: list[Solution] = []
    for sol in pmap(_one_start, tasks, executor):
        if sol is not None and not any(_same(sol, s, rtol) for s in found):
            found.append(sol)
    return sorted(found, key=lambda s: s.state.max_nu)
