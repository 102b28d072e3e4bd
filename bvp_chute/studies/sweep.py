"""A sweep: one scene solved over a list of values of one parameter, warm-starting along the way.

Each value is reached from the previous flowing state by natural-parameter continuation
(:func:`bvp_chute.solve.continuation.continue_in`); the first value, and every value of a
height-targeted scene (it searches its holdup itself), is solved from cold.  Where the
continuation does not reach a value the branch has ended (a fold, or the state ceases to
exist): the sweep says where and stops, or, if asked, solves the rest from cold.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

from ..model import CONTINUABLE, Scene
from ..solve.continuation import continue_in
from ..solve.options import SolverOptions
from ..solve.solution import failed_from, failure
from ..solve.strategy import solve
from .parallel import pmap

#: Parameters a sweep may vary: those continuation can follow, and the height.
SWEEPABLE = CONTINUABLE + ("height",)


def scene_at(base: Scene, param: str, value: float) -> Scene:
    """``base`` with ``param`` = value; sweeping the amount of material switches holdup/height."""
    if param not in SWEEPABLE:
        raise ValueError(f"param = {param!r} is not valid; allowed: {', '.join(SWEEPABLE)}")
    name = f"{base.name}_{param}{value:g}"
    if param == "holdup":
        return base.with_(holdup=value, height=None, name=name)
    if param == "height":
        return base.with_(height=value, holdup=None, name=name)
    return base.with_(**{param: value, "name": name})


ON_BRANCH_END = ("stop", "cold")


@dataclass
class Sweep:
    """What a sweep found: one Solution per value, and how each value was reached.

    ``branch_end`` is set when the branch followed ended before the last value (a fold, or
    the state ceased to exist): "between v1 and v2: ...".
    """

    param: str
    values: list
    solutions: list = field(default_factory=list)
    reached: list = field(default_factory=list)
    wall_time_s: float = 0.0
    branch_end: str = ""

    @property
    def n_flowing(self) -> int:
        return sum(s.success for s in self.solutions)


def _not_attempted(target: Scene, opt: SolverOptions, why: str):
    return failure(status="not_attempted", message=f"not attempted: {why}", scene=target,
                   formulation=opt.formulation, variant=target.model.variant, alpha_deg=target.alpha_deg,
                   guess="none", holdup=target.holdup if target.holdup is not None else math.nan)


def _chain(task):
    """A serial sweep over one chunk of values (top level: runs in workers)."""
    scene, param, values, opt, on_branch_end = task
    return sweep(scene, param, values, opt, on_branch_end=on_branch_end)


def sweep(scene: Scene, param: str, values, options: SolverOptions | None = None, on_result=None,
          on_branch_end: str = "stop", executor=None, chunks: int | None = None) -> Sweep:
    """Solve ``scene`` at each of ``values`` of ``param``.

    Parameters
    ----------
    scene : Scene
    param : str
        One of ``SWEEPABLE``.
    values : sequence of float
    options : SolverOptions, optional
    on_result : callable, optional
        Called as ``on_result(value, solution, reached, seconds)`` after each value (a
        progress bar, or writing each result as it comes).
    on_branch_end : {"stop", "cold"}
        When continuation from the last flowing state fails (the branch turns at a fold or
        ends), "stop" (default) records where and marks the remaining values
        "not_attempted"; "cold" solves each remaining value from cold starts (each within
        ``SolverOptions.time_budget``).
    executor : concurrent.futures.Executor, optional
        Split the values into ``chunks`` contiguous chunks (default 2; pass the number of
        workers), each a serial sweep from a cold start, run side by side
        (:mod:`bvp_chute.studies.parallel`); ``on_result`` is then called as chunks finish.

    Returns
    -------
    Sweep
        Every value's Solution (flowing or not; see ``Solution.success``) and how it was
        reached ("cold start", "continued from ... in N step(s)", ...).

    Raises
    ------
    ValueError
        Before any solve, if ``param`` or a value is not valid for the scene.
    """
    opt = options or SolverOptions()
    if on_branch_end not in ON_BRANCH_END:
        raise ValueError(f"on_branch_end = {on_branch_end!r} is not valid; allowed: "
                         f"{', '.join(map(repr, ON_BRANCH_END))}")
    values = [float(v) for v in values]
    targets = [scene_at(scene, param, v) for v in values]      # every value checked up front
    out = Sweep(param=param, values=values)
    t_all = time.perf_counter()
    if executor is not None and len(values) > 1:
        k = max(2, min(len(values), chunks or 2))
        bounds = [round(i * len(values) / k) for i in range(k + 1)]
        parts = [values[a:b] for a, b in zip(bounds, bounds[1:]) if b > a]
        for i, sub in enumerate(pmap(_chain, [(scene, param, part, opt, on_branch_end) for part in parts],
                                     executor)):
            out.solutions += sub.solutions
            out.reached += [f"{r} (chunk {i + 1} of {len(parts)})" for r in sub.reached]
            if sub.branch_end and not out.branch_end:
                out.branch_end = sub.branch_end
            if on_result is not None:
                for v, sol, r in zip(sub.values, sub.solutions, sub.reached):
                    on_result(v, sol, r, sol.wall_time_s)
        out.wall_time_s = time.perf_counter() - t_all
        return out
    prev, prev_v = None, None
    for v, target in zip(values, targets):
        t0 = time.perf_counter()
        sol, reached = None, "cold start"
        if out.branch_end and on_branch_end == "stop":
            sol, reached = _not_attempted(target, opt, f"the branch ended {out.branch_end}"), "not attempted"
        elif prev is not None and param in CONTINUABLE and target.height is None:
            cont, steps = continue_in(prev, param, v, opt, first_step=v - prev_v)
            if cont.success and math.isclose(getattr(cont.scene, param), v, rel_tol=1e-12, abs_tol=1e-15):
                sol = replace(cont, scene=target, continuation=tuple(steps), wall_time_s=time.perf_counter() - t0)
                reached = f"continued from {param} = {prev_v:g} in {len(steps)} step(s)"
            else:
                last = getattr(cont.scene, param)
                out.branch_end = (f"between {param} = {last:g} and {v:g}: continuation from {prev_v:g} stopped "
                                  f"at {last:g} (a fold, or the state ceases to exist)")
                if on_branch_end == "stop":
                    sol = failed_from(cont, "continuation_failed", f"the branch ended {out.branch_end}",
                                      scene=target, continuation=tuple(steps),
                                      wall_time_s=time.perf_counter() - t0)
                    reached = "branch ended"
                else:
                    reached = f"continuation from {param} = {prev_v:g} failed; cold start"
        if sol is None:
            sol = solve(target, opt)
        out.solutions.append(sol)
        out.reached.append(reached)
        if on_result is not None:
            on_result(v, sol, reached, time.perf_counter() - t0)
        if sol.success:
            prev, prev_v = sol, v
            if on_branch_end == "cold":
                out.branch_end = ""
    out.wall_time_s = time.perf_counter() - t_all
    return out


__all__ = ["ON_BRANCH_END", "SWEEPABLE", "Sweep", "scene_at", "sweep"]
