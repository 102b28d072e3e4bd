"""The census against the multi-start search, on every parameter set of the paper's figures 3-19.

Run:  python validation/census_vs_starts.py [--jobs N] [--reading NAME] [--out DIR]

For each distinct parameter set (27) under each reading, the steady states of

* the census (:func:`bvp_chute.solve.census.census`) at the scene's holdup or height, polished by
  collocation; and
* the multi-start search that came before it: holdup given, ``find_all(method="starts")``
  (24 cold collocation starts); height given, those 24 starts at the holdup 0.3 H, each converged
  state followed to the height by the secant target, and ``solve(search="starts")``.

Two states are the same when their slip velocity and H(1e-2) agree to 1e-6.  Every disagreement
is listed: a state the starts found that the census did not is a census failure (the script exits
1); a state only the census found is one no start reached, and the table says what kind of state
it is.  Writes DIR/census_vs_starts.md and .json (default DIR out/validation; ``--out
validation/results`` updates the committed table).
"""
from __future__ import annotations

import argparse
import json
import math
import time
import warnings
from pathlib import Path

import numpy as np

from bvp_chute import ModelOptions, SolverOptions
from bvp_chute.model import READINGS
from bvp_chute.model.scenes import BUILTIN
from bvp_chute.reproduce.cases import distinct_sets
from bvp_chute.solve import solve, solve_for_height
from bvp_chute.solve.census import census
from bvp_chute.studies.multiplicity import find_all
from bvp_chute.studies.parallel import executor_for, imap

SAME = 1e-6
#: no wall-clock budget: the same result under any load
OPT = SolverOptions(time_budget=1e6, attempt_seconds=1e6)


def _key(slip, H):
    return (float(slip), float(H))


def _same(a, b):
    return all(abs(x - y) <= SAME * max(abs(x), abs(y), 1e-12) or (math.isnan(x) and math.isnan(y))
               for x, y in zip(a, b))


def starts_states(scene):
    if scene.holdup is not None:
        sols = [s for s in find_all(scene, OPT, method="starts") if s.status == "converged"]
    else:
        base = scene.with_(height=None, holdup=0.3 * scene.height)
        sols = []
        for s0 in [s for s in find_all(base, OPT, method="starts") if s.status == "converged"]:
            s = solve_for_height(scene, OPT, guess=s0)
            if s.status == "converged":
                sols.append(s)
        s = solve(scene, OPT, search="starts")
        if s.status == "converged":
            sols.append(s)
    out = []
    for s in sols:
        k = _key(s.state.slip_velocity, s.state.height[1e-2])
        if not any(_same(k, o[0]) for o in out):
            out.append((k, s.verdict, s.state.holdup))
    return out


def census_states(scene):
    c = census(scene, solver=OPT)
    out = []
    for st in c.states:
        k = _key(st.slip_velocity, st.height[1e-2])
        polished = st.solution is not None and st.solution.status == "converged"
        out.append((k, st.solution.verdict if polished else st.verdict, st.holdup, st.flag))
    return out, c.certificate, all(e.certified for e in c.ends)


def compare(task):
    name, reading = task
    sc = BUILTIN[name].with_(model=ModelOptions.preset(reading))
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        cs, cert, certified = census_states(sc)
        t1 = time.perf_counter()
        ss = starts_states(sc)
        t2 = time.perf_counter()
    only_starts = [s for s in ss if not any(_same(s[0], c[0]) for c in cs)]
    only_census = [c for c in cs if not any(_same(c[0], s[0]) for s in ss)]
    return dict(scene=name, reading=reading, census=[list(c[:3]) + [c[3]] for c in cs],
                starts=[list(s) for s in ss], only_starts=[list(s) for s in only_starts],
                only_census=[list(c[:3]) + [c[3]] for c in only_census], certificate=cert, certified=certified,
                census_s=t1 - t0, starts_s=t2 - t1)


def _states(lst):
    return "; ".join(f"{v[1]} (slip {v[0][0]:.4g}, H {v[0][1]:.4g})" for v in lst) or "none"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--reading", choices=tuple(READINGS), default=None, help="one reading (default: all three)")
    ap.add_argument("--out", default="out/validation")
    args = ap.parse_args(argv)
    readings = [args.reading] if args.reading else list(READINGS)
    tasks = [(name, rd) for rd in readings for name in distinct_sets()]
    t0 = time.perf_counter()
    with executor_for(args.jobs) as ex:
        rows = list(imap(compare, tasks, ex))
    total = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "census_vs_starts.json").write_text(json.dumps(rows, indent=1))
    n_agree = sum(not r["only_starts"] and not r["only_census"] for r in rows)
    n_missed = sum(bool(r["only_starts"]) for r in rows)
    n_more = sum(bool(r["only_census"]) for r in rows)
    lines = ["# The census against the multi-start search", "",
             f"Generated by `python validation/census_vs_starts.py --jobs {args.jobs}` ({total:.0f} s). Every distinct "
             "parameter set of figures 3-19 under each reading; the census at the scene's holdup or height against "
             "the 24-start search (and, for a height, the secant target from each state it reached). Two states "
             f"are the same when slip and H(1e-2) agree to {SAME:g}.", "",
             f"{len(rows)} cases: {n_agree} agree state for state; in {n_missed} the starts found a state the census "
             f"did not (a census failure); in {n_more} the census found states no start reached.", "",
             "| set | reading | census | starts | only the census | only the starts | census (s) | starts (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | `{r['reading']}` | {len(r['census'])} | {len(r['starts'])} | "
                     f"{_states(r['only_census']) if r['only_census'] else '-'} | "
                     f"{_states(r['only_starts']) if r['only_starts'] else '-'} | {r['census_s']:.1f} | "
                     f"{r['starts_s']:.1f} |")
    lines += ["", "Which is right: a state only the census found is a zero of the wall residual that the collocation "
              "polish confirmed (its class is the polished state's); the starts did not reach it because none of "
              "their initial profiles lies in its basin of attraction, which is what a multi-start search cannot "
              "rule out. A state only the starts found would be a zero the census missed: "
              + ("there is none." if not n_missed else "see the rows above (the census must be mended).")]
    (out / "census_vs_starts.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 1 if n_missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
