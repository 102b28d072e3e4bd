"""``python -m symbolic generate [--out DIR]`` | ``python -m symbolic report --out DIR``."""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m symbolic",
                                 description="Derive the chute-flow model and generate its numerics.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("generate", help="write the plain-numpy modules into bvp_chute/_generated")
    g.add_argument("--out", default=None, help="output folder (default: bvp_chute/_generated)")
    rp = sub.add_parser("report", help="write derivation.md and derivation.tex")
    rp.add_argument("--out", required=True, help="output folder")
    args = ap.parse_args(argv)
    if args.cmd == "generate":
        from .codegen import DEFAULT_OUT, generate
        generate(args.out or DEFAULT_OUT, verbose=True)
    else:
        from .report import write_report
        for p in write_report(args.out):
            print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
