"""The ``chute`` command.

Exit codes: 0 success; 1 the solver found no flowing solution (the summary is still
written, with the reason); 2 invalid input or usage (one line on stderr, no traceback).
"""
from __future__ import annotations

import argparse
import sys

from . import scenes
from .solver import SolverOptions, solve


class _Usage(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise _Usage(message)


def _parser():
    ap = _Parser(prog="chute", description="Steady granular flow down a bumpy inclined chute "
                 "(Cao, Ahmadi & Massoudi 1996).")
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("solve", help="solve a scene and write profile.csv, summary.json, profile.png")
    s.add_argument("scene", nargs="?", default=scenes.DEFAULT,
                   help=f"a built-in scene name (default {scenes.DEFAULT})")
    s.add_argument("--out", default="out", help="output folder (default ./out)")
    s.add_argument("--formulation", default="overburden", choices=("overburden", "height"))
    s.add_argument("--tol", type=float, default=1e-8)
    sub.add_parser("scenes", help="list the built-in scenes")
    r = sub.add_parser("report", help="write the symbolic derivation report (needs sympy)")
    r.add_argument("--out", required=True)
    return ap


def _scene(name):
    return scenes.builtin(name)


def main(argv=None) -> int:
    try:
        args = _parser().parse_args(argv)
        if args.cmd == "scenes":
            for name, sc in sorted(scenes.BUILTIN.items()):
                amount = f"holdup={sc.holdup:g}" if sc.holdup is not None else \
                    f"height={sc.height:g} (nu_s={sc.surface_nu:g})"
                print(f"{name:12s} alpha={sc.alpha_deg:g} r={sc.r:g} r_w={sc.r_w:g} mu={sc.mu:g} "
                      f"mu_w={sc.mu_w:g} s_hat={sc.s_hat:g} d_hat={sc.d_hat:g} {amount}")
            return 0
        if args.cmd == "report":
            try:
                from symbolic.report import write_report
            except ImportError as e:
                raise _Usage(f"the report needs sympy and the symbolic package ({e}); "
                             "install with pip install -e '.[symbolic]'")
            for p in write_report(args.out):
                print(f"wrote {p}")
            return 0
        scene = _scene(args.scene)
        opt = SolverOptions(formulation=args.formulation, tol=args.tol)
    except (_Usage, ValueError) as e:
        print(f"chute: error: {e}", file=sys.stderr)
        return 2
    from .output import write_solution
    sol = solve(scene, opt)
    paths = write_solution(sol, args.out)
    d = sol.summary()
    print(f"{scene.name}: {sol.status} ({sol.message})")
    if sol.success:
        print(f"  slip velocity {d['slip_velocity']:.6g}, surface velocity {d['surface_velocity']:.6g}, "
              f"flow rate {d['flow_rate']:.6g}, wall nu {d['wall_nu']:.6g}, max nu {d['max_nu']:.6g}")
        print(f"  H(1e-3) = {d['height']['0.001']:.6g}, mean nu = {d['mean_nu']['0.001']:.6g}, "
              f"regime {sol.regime}, nodes {sol.nodes}, balances: mass {d['mass_balance_error']:.1e}, "
              f"momentum {d['momentum_balance_error']:.1e}, energy {d['energy_balance_error']:.1e}")
    for p in paths:
        print(f"  wrote {p}")
    return 0 if sol.success else 1


if __name__ == "__main__":
    sys.exit(main())
