"""Every distinct converged steady state a family of physically different starts reaches.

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


def find_all(scene: Scene, options: SolverOptions | None = None, rtol: float = 1e-5,
             nu_starts=NU_STARTS, w_factors=W_FACTORS, executor=None) -> list[Solution]:
    """Distinct converged steady states of ``scene`` (holdup given), sorted by max nu.

    Uses the overburden formulation; each solution's ``guess`` names its start as
    "nu_c=..., w x ...".  Flowing states are successes; plugs and nonphysical states are
    returned too (``success`` False, ``verdict`` says which), so that a caller can report
    them; count flows with ``[s for s in find_all(...) if s.success]``.  ``executor`` (a
    :class:`concurrent.futures.Executor`; see :mod:`bvp_chute.studies.parallel`) runs the
    starts side by side; the result does not depend on it.
    """
    if scene.holdup is None:
        raise ValueError(f"scene {scene.name!r} gives a height; find_all needs a holdup")
    opt = dataclasses.replace(options or SolverOptions(), formulation="overburden", continuation=False)
    P = Problem.from_scene(scene)
    x = np.linspace(0.0, opt.x_top, opt.initial_nodes)
    tasks = [(P, opt, x, nu_c, wf) for nu_c in nu_starts for wf in w_factors]
    found: list[Solution] = []
    for sol in pmap(_one_start, tasks, executor):
        if sol is not None and not any(_same(sol, s, rtol) for s in found):
            found.append(sol)
    return sorted(found, key=lambda s: s.state.max_nu)
