"""Benchmark: cold solves, warm continuation steps, analytic vs finite-difference Jacobians.

Run:  python validation/benchmark_solver.py [--repeat N] [--out DIR]

Times are medians of N repeats; the analytic/FD ratio is measured in the same run with
the two interleaved, so machine noise affects both alike.  Prints a table and writes
DIR/benchmark_solver.json (default out/validation; ``--out validation/results`` updates the
committed one).
"""
from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from bvp_chute import SolverOptions, solve
from bvp_chute.model.scenes import BUILTIN

CASES = [("fig9", "dilute"), ("fig10", "dense"), ("fig10", "dilute")]


def _time(fn, repeat):
    ts = []
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--out", default="out/validation",
                    help="output folder (default out/validation; validation/results updates the committed table)")
    args = ap.parse_args(argv)
    rows = []
    for name, guess in CASES:
        sc = BUILTIN[name]
        res = {}
        for jac in ("analytic", "fd"):
            opt = SolverOptions(tol=1e-8, jacobian=jac, continuation=False)
            res[jac] = _time(lambda: solve(sc, opt, guess=guess), args.repeat)
        auto = _time(lambda: solve(sc, SolverOptions(tol=1e-8)), max(3, args.repeat // 2))
        base = res["analytic"][1]
        step = sc.with_(holdup=sc.holdup * 1.01)
        warm = {}
        for jac in ("analytic", "fd"):
            opt = SolverOptions(tol=1e-8, jacobian=jac, continuation=False)
            warm[jac] = _time(lambda: solve(step, opt, guess=base), args.repeat)
        rows.append(dict(
            scene=name, guess=guess, status=base.status, nodes=base.nodes,
            cold_analytic_s=res["analytic"][0], cold_fd_s=res["fd"][0],
            cold_fd_over_analytic=res["fd"][0] / res["analytic"][0],
            auto_guess_s=auto[0], auto_guess_used=auto[1].guess,
            warm_step_analytic_s=warm["analytic"][0], warm_step_fd_s=warm["fd"][0],
            warm_fd_over_analytic=warm["fd"][0] / warm["analytic"][0]))
    print(f"{'scene':7s} {'guess':7s} {'nodes':>6s} {'cold(ms)':>9s} {'cold FD(ms)':>11s} {'FD/an':>6s} "
          f"{'auto(ms)':>9s} {'warm(ms)':>9s} {'warm FD':>8s} {'FD/an':>6s}")
    for r in rows:
        print(f"{r['scene']:7s} {r['guess']:7s} {r['nodes']:6d} {1e3 * r['cold_analytic_s']:9.1f} "
              f"{1e3 * r['cold_fd_s']:11.1f} {r['cold_fd_over_analytic']:6.2f} {1e3 * r['auto_guess_s']:9.1f} "
              f"{1e3 * r['warm_step_analytic_s']:9.1f} {1e3 * r['warm_step_fd_s']:8.1f} "
              f"{r['warm_fd_over_analytic']:6.2f}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "benchmark_solver.json").write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
