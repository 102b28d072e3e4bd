"""Which census states the paper's own iteration (§5) can reach (bvp_chute.reproduce.scheme_stability):
writes scheme_stability.md and scheme_stability.json.

    python validation/scheme_stability.py [--out DIR] [--reading NAME] [--markdown-only]

DIR is out/validation by default; ``--out validation/results`` updates the committed report.

``--markdown-only`` rewrites the .md from the .json already in --out (no computation).

One BLAS thread: the eigenproblems (order 301) gain nothing from threads, and two threads on a shared
two-core machine made LAPACK's dense solver 50 times slower (set before NumPy is imported; an
OPENBLAS_NUM_THREADS already set is kept).
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from bvp_chute.reproduce.scheme_stability import READINGS_STUDIED, markdown, run  # noqa: E402
from bvp_chute.studies.warned import summary  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/validation")
    ap.add_argument("--reading", choices=READINGS_STUDIED, default=None, help="one reading (default: all)")
    ap.add_argument("--markdown-only", action="store_true", help="rewrite the .md from the .json in --out")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if args.markdown_only:
        r = json.loads((out / "scheme_stability.json").read_text())
    else:
        t0 = time.perf_counter()
        r = run(readings=(args.reading,) if args.reading else READINGS_STUDIED)
        r["wall_time_s"] = time.perf_counter() - t0
        out.mkdir(parents=True, exist_ok=True)
        (out / "scheme_stability.json").write_text(json.dumps(r, indent=1, default=str))
    md = markdown(r)
    md += (f"\nWarnings raised while computing, outside the scheme's runs: {summary(r['warnings'])}.  Run time "
           f"{r['wall_time_s']:.0f} s "
           "(one BLAS thread).\n")
    (out / "scheme_stability.md").write_text(md)
    print(f"wrote {out / 'scheme_stability.md'}")


if __name__ == "__main__":
    main()
