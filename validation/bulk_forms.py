"""What the bulk decides: the energy bound and the census under the printed bulk forms.

Run:  python validation/bulk_forms.py [--jobs N] [--out DIR]

The three readings differ only in the wall's G2; every one shares the derived bulk.  But whether
a steady state can exist is decided first by the bulk: the ratio of production to dissipation
P/eps = tan^2(alpha) nu F0/(F1 F2) contains no wall term (:mod:`bvp_chute.solve.energy`).  This
study flips the bulk forms the paper prints and asks, per distinct parameter set of figures 3-19
(27), what changes:

* **the energy bound** (no solve) at the set's holdup (0.3 H/d where the caption gives a height),
  for every reading x ``f0_collision`` (4 nu chi of (8), or 4 mu chi as (34) prints) x
  ``shear_rate`` ((38) or (54)) x ``wall_energy_sign`` (derived or as (47)/(50) print it): the
  bound's case, and whether it excludes a steady flow there;
* **the census** at the set's holdup or height for every reading x ``f0_collision``: the number
  of flowing states (and the classes of the others).

``f3_bracket`` and ``f3_coefficient`` change the conduction only, not P/eps nor the wall supply,
so they do not enter the bound; they are left to the full lattice.  Writes DIR/bulk_forms.md and
DIR/bulk_forms.csv (default DIR out/validation; ``--out validation/results`` updates the
committed tables).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import time
import warnings
from pathlib import Path

from bvp_chute import ModelOptions
from bvp_chute.model import READINGS
from bvp_chute.model.scenes import BUILTIN
from bvp_chute.reproduce.cases import distinct_sets
from bvp_chute.solve.census import census
from bvp_chute.solve.energy import existence_bound
from bvp_chute.solve.problem import Problem
from bvp_chute.studies.parallel import executor_for, imap

F0 = ("nu", "mu")
SHEAR = ("eq38", "eq54")
SIGN = ("derived", "printed")
SHORT = {"no_flow_dissipative": "excluded (dissipative)", "no_flow_productive": "excluded (productive)",
         "min_holdup": "m_min", "wall_sink": "wall sink", "wall_mixed": "wall mixed", "none": "-", "not_applied": "n/a"}


def _model(reading, f0="nu", shear="eq38", sign="derived"):
    return ModelOptions(reading=reading, f0_collision=f0, shear_rate=shear, wall_energy_sign=sign)


def _at_holdup(sc):
    return sc if sc.holdup is not None else sc.with_(height=None, holdup=0.3 * sc.height)


def bound_cell(sc, reading, f0, shear, sign):
    s = _at_holdup(sc).with_(model=_model(reading, f0, shear, sign))
    b = existence_bound(Problem.from_scene(s))
    return dict(case=b.case, excludes=b.excludes(s.holdup), min_holdup=b.min_holdup,
                ratio_lo=b.ratio_range[0], ratio_hi=b.ratio_range[1], holdup=s.holdup)


def census_cell(task):
    name, reading, f0 = task
    sc = BUILTIN[name].with_(model=_model(reading, f0))
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = census(sc)                       # at the scene's holdup, or its height
    confirmed = [st for st in c.states if not st.flag]
    return dict(set=name, reading=reading, f0_collision=f0, flowing=sum(st.verdict == "flowing" for st in confirmed),
                others=[st.verdict for st in confirmed if st.verdict != "flowing"],
                unconfirmed=len(c.states) - len(confirmed), seconds=time.perf_counter() - t)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/validation", help="output folder (default out/validation)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes for the census (default 1)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        raise SystemExit(f"--jobs = {args.jobs!r} is not valid; allowed: an integer >= 1")
    t0 = time.perf_counter()
    sets = list(distinct_sets())
    rows = []
    for name in sets:
        for reading, f0, shear, sign in itertools.product(READINGS, F0, SHEAR, SIGN):
            rows.append(dict(set=name, reading=reading, f0_collision=f0, shear_rate=shear, wall_energy_sign=sign,
                             **bound_cell(BUILTIN[name], reading, f0, shear, sign)))
    tasks = [(name, reading, f0) for name in sets for reading in READINGS for f0 in F0]
    with executor_for(args.jobs) as ex:
        cen = list(imap(census_cell, tasks, ex))
    by_c = {(c["set"], c["reading"], c["f0_collision"]): c for c in cen}
    by_b = {(r["set"], r["reading"], r["f0_collision"], r["shear_rate"], r["wall_energy_sign"]): r for r in rows}

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "bulk_forms.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["set", "reading", "f0_collision", "shear_rate", "wall_energy_sign", "holdup", "bound_case",
                    "bound_excludes", "min_holdup", "P_over_eps_min", "P_over_eps_max", "census_flowing",
                    "census_others"])
        for r in rows:
            c = by_c[(r["set"], r["reading"], r["f0_collision"])] if (r["shear_rate"], r["wall_energy_sign"]) == \
                ("eq38", "derived") else None
            w.writerow([r["set"], r["reading"], r["f0_collision"], r["shear_rate"], r["wall_energy_sign"],
                        f"{r['holdup']:.6g}", r["case"], r["excludes"], f"{r['min_holdup']:.6g}",
                        f"{r['ratio_lo']:.6g}", f"{r['ratio_hi']:.6g}",
                        "" if c is None else c["flowing"], "" if c is None else " ".join(c["others"])])

    def cell(name, reading, f0):
        b = by_b[(name, reading, f0, "eq38", "derived")]
        c = by_c[(name, reading, f0)]
        bound = SHORT[b["case"]] + (f" {b['min_holdup']:.3g}" if b["case"] == "min_holdup" else "")
        if b["case"] == "min_holdup" and not b["excludes"]:
            bound += " (met)"
        flows = f"{c['flowing']} flowing" + (f" + {', '.join(c['others'])}" if c["others"] else "")
        return f"{bound}; P/eps {b['ratio_lo']:.2f}-{b['ratio_hi']:.2f}; {flows}"

    lines = ["# What the bulk decides: the energy bound and the census under the printed bulk forms", "",
             f"Generated by `python validation/bulk_forms.py` in {time.perf_counter() - t0:.0f} s "
             f"(--jobs {args.jobs}). Each of the 27 distinct parameter sets of figures 3-19 (named by its first "
             "scene), at its holdup (the bound at 0.3 H/d where the caption gives a height; the census at the "
             "height itself). Cells: the energy bound's case with (38)'s shear rate and the derived sign of "
             "(50) (excluded: no steady flow at any holdup; m_min: none below that holdup; -: the bound "
             "decides nothing, P/eps crosses 1), the range of P/eps over nu, then the census's flowing "
             "states and the classes of the others.", "",
             "| set | " + " | ".join(f"`{rd}`, {f0}" for rd in READINGS for f0 in F0) + " |",
             "|---|" + "---|" * (2 * len(READINGS))]
    for name in sets:
        lines.append(f"| {name} | " + " | ".join(cell(name, rd, f0) for rd in READINGS for f0 in F0) + " |")

    # what each printed form does to the bound, flipped alone from the reading's derived bulk
    lines += ["", "## Each printed form alone: sets whose steady flow the bound excludes", "",
              "| reading | derived bulk | f0_collision = mu | shear_rate = eq54 | wall_energy_sign = printed | "
              "all three |", "|---|---|---|---|---|---|"]
    for rd in READINGS:
        combos = [("nu", "eq38", "derived"), ("mu", "eq38", "derived"), ("nu", "eq54", "derived"),
                  ("nu", "eq38", "printed"), ("mu", "eq54", "printed")]
        counts = [sum(by_b[(n, rd, *k)]["excludes"] for n in sets) for k in combos]
        lines.append(f"| `{rd}` | " + " | ".join(str(x) for x in counts) + " |")
    lines += ["", "## The census: sets with a flowing state", "",
              "| reading | f0_collision = nu (derived, (8)) | f0_collision = mu ((34) as printed) |", "|---|---|---|"]
    for rd in READINGS:
        n = {f0: [s for s in sets if by_c[(s, rd, f0)]["flowing"]] for f0 in F0}
        lines.append(f"| `{rd}` | {len(n['nu'])}: {', '.join(n['nu']) or '-'} | {len(n['mu'])}: "
                     f"{', '.join(n['mu']) or '-'} |")
    unconf = [c for c in cen if c["unconfirmed"]]
    if unconf:
        lines += ["", "States the collocation polish did not confirm (left out above): " +
                  "; ".join(f"{c['set']} `{c['reading']}` f0 {c['f0_collision']}: {c['unconfirmed']}" for c in unconf)]
    (out / "bulk_forms.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out / 'bulk_forms.md'} and {out / 'bulk_forms.csv'}")


if __name__ == "__main__":
    main()
