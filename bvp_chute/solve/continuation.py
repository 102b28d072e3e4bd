"""Natural-parameter continuation: step a scene parameter, warm-starting each attempt.

``continue_in`` steps one scalar scene parameter from a converged start toward a target.
Each step is one attempt (:func:`bvp_chute.solve.attempt.run`) from the previous profile;
the step adapts (halved on failure, grown by 1.5 on success).  Folds are not followed here:
where the branch turns back the steps keep failing and the continuation ends with a reason
(pseudo-arclength continuation through folds is :mod:`bvp_chute.studies.branch`).
"""
from __future__ import annotations

import time

from ..model import CONTINUABLE, Scene
from .attempt import run, to_solution, warm_states
from .options import SolverOptions
from .problem import Problem
from .solution import Solution

#: The step grows by this factor after a success and shrinks by SHRINK after a failure: a
#: failure costs a full attempt, so shrink faster than grow (classic 1.5/0.5 step control).
GROW, SHRINK = 1.5, 0.5
#: The continuation gives up when the step falls below this fraction of the whole span.
MIN_STEP = 1e-6
ACCEPT = ("flowing", "converged")


def scene_at(scene: Scene, param: str, value: float) -> Scene:
    """``scene`` with ``param`` = ``value`` (validated: ValueError outside the allowed range)."""
    return scene.with_(**{param: float(value)})


def warm_solve(sol: Solution, scene: Scene, opt: SolverOptions, deadline: float | None = None) -> Solution:
    """One attempt for ``scene`` from the converged profile ``sol`` (a warm start); ``deadline``
    as in :func:`bvp_chute.solve.attempt.run`."""
    t0 = time.perf_counter()
    P = Problem.from_scene(scene)
    s0, y0 = warm_states(P, sol, opt)
    att = run(P, s0, y0, opt, deadline=deadline)
    return to_solution(P, att, opt, "warm start", [("warm start", att.status, att.message)], t0=t0)


def continue_in(start: Solution, param: str, target: float, opt: SolverOptions, max_steps=None,
                first_step=None, accept="flowing", deadline: float | None = None):
    """Continue the converged ``start`` in ``param`` to ``target``.

    ``accept`` is "flowing" (a step counts only if it reaches a flowing state, the default)
    or "converged" (any converged state: plugs and nonphysical states too, so that a height
    target can say what is there).  Returns (solution, steps): the last solution reached and
    the list of (param, value, status) of every step tried.  Past ``deadline`` (a
    ``time.perf_counter()`` reading) no further step is tried.
    """
    if param not in CONTINUABLE:
        raise ValueError(f"param = {param!r} is not valid; allowed: {', '.join(CONTINUABLE)}")
    if accept not in ACCEPT:
        raise ValueError(f"accept = {accept!r} is not valid; allowed: {', '.join(map(repr, ACCEPT))}")
    max_steps = max_steps or opt.max_continuation_steps
    cur = start
    v0 = float(getattr(cur.scene, param))
    span = target - v0
    step = first_step if first_step is not None else span / 4.0
    steps = []
    v = v0
    for _ in range(max_steps):
        if v == target:
            break
        nxt = target if abs(target - v) <= abs(step) else v + step
        try:
            sc = scene_at(cur.scene, param, nxt)
        except ValueError as e:                 # the step left the parameter's valid range
            steps.append((param, nxt, f"invalid: {e}"))
            break
        sol = warm_solve(cur, sc, opt, deadline)
        steps.append((param, nxt, sol.status if sol.verdict in (None, "flowing") else f"converged ({sol.verdict})"))
        if sol.status == "time_budget":
            break
        if sol.success or (accept == "converged" and sol.status == "converged"):
            cur, v = sol, nxt
            step *= GROW
        else:
            step *= SHRINK
            if abs(step) < MIN_STEP * max(abs(span), 1e-12):
                break
    return cur, steps


__all__ = ["continue_in", "scene_at", "warm_solve"]
