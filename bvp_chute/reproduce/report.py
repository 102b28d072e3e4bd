"""``chute reproduce``: the paper verified figure by figure, in one report.

:func:`reproduce` runs the group modules for the figures asked for, then (for ``all``) the
existence scan and the conclusions, and writes ``OUTDIR/REPORT.md``: a summary table, one
section per figure with its picture, the stated numbers, the conclusions (i)-(xii), the
existence window, the closure check and how much each erratum choice moves the results.
Everything in it is computed by this run (or read from its cache of solved cases).
"""
from __future__ import annotations

import datetime
import hashlib
import json
import math
import platform
import textwrap
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import scipy

from ..io import runlog
from ..io.results import jsonable
from ..solve.admissibility import NEAR_PACKED_GAPS, NEAR_PACKED_SHARE
from ..solve.attempt import FROZEN_W
from ..solve.census import CLASSES
from ..solve.energy import BOUND_ASSUMPTIONS, BOUND_CASES
from ..studies.parallel import executor_for
from ..studies.warned import merged, summary
from .cases import GROUPS, SPECS, case_of, parse_target
from .conclusions import TEXT as CONCLUSION_TEXT
from .conclusions import alpha_ranges, conclusions, window_text
from .existence import contradictions, scan_existence, summary_rows
from .figplots import plot_existence
from .run import CACHEDIR, FIGDIR, Progress, flowing_curves, run_group, solve_sets
from .stated import H_RTOL, stated_numbers
from .walls import report_section as walls_section
from .walls import run as walls_run
from .states import CLOSURE_SENSITIVE, OTHER_CLOSURES, PRESETS, TREND_STEPS, short_verdict

#: The derivation report's erratum behind each switch (docs/derivation.md §8).
ERRATUM_OF = {"b_reading": "9 ((17): B's grouping)", "b_length": "8 ((16), (46) vs (B15): sigma or d)",
              "g2_prefactor": "7 ((46): G2's prefactor)", "wall_friction": "17 ((15) vs (B24): 2 mu_w or "
                                                                            "(pi/2) mu_w)"}

#: no line of REPORT.md is longer than this (prose is wrapped; tables are kept short)
MAX_LINE = 400
#: the folder of the per-figure pages (and the conclusions' page), relative to the report
PAGEDIR = "figures"
_SYMBOL = {"supported": "✓", "contradicted": "✗", "mixed": "±", "not testable": "–", "disagrees (proved)": "✗!"}


def wrap_markdown(lines, width: int = 100) -> list:
    """Prose lines longer than ``width`` wrapped (list items keep their indent); table rows, headings,
    pictures and code fences are left as they are."""
    out, fence = [], False
    for line in lines:
        for ln in str(line).split("\n"):
            if ln.startswith("```"):
                fence = not fence
            if fence or len(ln) <= width or ln.lstrip().startswith(("|", "#", "![")):
                out.append(ln)
                continue
            lead = len(ln) - len(ln.lstrip())
            item = ln.lstrip().startswith(("- ", "* ")) or ln.lstrip()[:3].rstrip(".").isdigit()
            out.append(textwrap.fill(ln, width, initial_indent="", subsequent_indent=" " * (lead + (2 if item else 0)),
                                     break_long_words=False, break_on_hyphens=False))
    return "\n".join(out).split("\n")


def _figure_cell(spec, by: dict, stated_rows) -> str:
    """One symbol and one short reason: a figure under one reading."""
    k, n = flowing_curves(spec, by)
    mine = [r for r in stated_rows if r["figure"] == spec.number]
    agree = sum(r["verdict"] == "agrees" for r in mine)
    tested = sum(r["verdict"] in ("agrees", "disagrees") for r in mine)
    if k == 0:
        kinds = sorted({by[name].verdict for name in spec.scenes} - {"nothing"})
        return "✗! no flow" + (f" ({', '.join(kinds)} only)" if kinds else " (no steady state)")
    head = "✓" if k == n else "◐"
    cell = f"{head} {k}/{n} curves flow" if n > 1 else f"{head} flows"
    if tested:
        cell += f"; stated {agree}/{tested} agree"
        if agree < tested and head == "✓":
            cell = "±" + cell[1:]
    return cell


def glance_tables(cases: dict, stated: dict, concl: dict, numbers) -> list:
    """The report's first screen: figures x readings and conclusions (i)-(xii) x readings."""
    rds = list(cases)
    lines = ["| figure | the paper draws | " + " | ".join(f"`{rd}`" for rd in rds) + " |",
             "|---|---|" + "---|" * len(rds)]
    for n in numbers:
        spec = SPECS[n]
        what = spec.caption.split(";")[0]
        what = what if len(what) <= 60 else what[:57] + "..."
        lines.append(f"| [{n}]({PAGEDIR}/fig{n:02d}.md) | {what} | "
                     + " | ".join(_figure_cell(spec, {nm: cases[rd][nm] for nm in spec.scenes}, stated[rd])
                                  for rd in rds) + " |")
    lines += ["", "✓ every curve has a flowing state; ◐ some do; ± flows, but a stated number disagrees; ✗! no "
              "flowing state for any curve: the census (every steady state) proves the paper's flow absent. "
              "\"stated k/m\": of the numbers the text states for that figure, k agree.", ""]
    lines += ["| conclusion | " + " | ".join(f"`{rd}`" for rd in rds) + " |", "|---|" + "---|" * len(rds)]
    for cid in [r["id"] for r in next(iter(concl.values()))]:
        cells = []
        for rd in rds:
            r = next(x for x in concl[rd] if x["id"] == cid)
            c = _SYMBOL.get(r["verdict"], "?") + " " + r["verdict"]
            if r["verdict"] in ("supported", "contradicted", "mixed"):
                c += f" {r['n_ok']}/{r['n_bad']}"
            cells.append(c)
        text = CONCLUSION_TEXT[cid]
        lines.append(f"| [({cid})]({PAGEDIR}/conclusions.md#{cid}) {text[:70] + ('...' if len(text) > 70 else '')} | "
                     + " | ".join(cells) + " |")
    lines += ["", "✓ supported; ✗ contradicted; ± mixed (a/b: agreeing/disagreeing pieces of evidence on the cases "
              "the conclusion is about); ✗! disagrees, proved (those cases have no flowing state); – not testable. "
              "The rule: `bvp_chute/reproduce/conclusions.py`; each conclusion's evidence: "
              f"[`{PAGEDIR}/conclusions.md`]({PAGEDIR}/conclusions.md).", ""]
    return lines


def conclusions_page(concl: dict) -> list:
    """Every conclusion's evidence, per reading (the numbers the report's table summarises)."""
    lines = ["# Conclusions (i)-(xii): the evidence", "", "Back to [the report](../REPORT.md).", ""]
    ids = [r["id"] for r in next(iter(concl.values()))]
    for cid in ids:
        lines += [f"## ({cid})", "", f"*{CONCLUSION_TEXT[cid]}*", ""]
        for rd, rows in concl.items():
            r = next(x for x in rows if x["id"] == cid)
            extra = "".join(f"; {k.replace('_', ' ')}: {r[k]}" for k in ("verdict_fixed_H", "label_s6") if k in r)
            lines.append(f"- `{rd}`: **{r['label']}**{extra}" + (f". {r['why']}" if r["why"] else ""))
            if r["numbers"] and r["numbers"] != "-":
                lines.append(f"  - numbers: {r['numbers']}")
        lines.append("")
    return lines


def figure_page(n: int, section: str, stated: dict) -> list:
    """The page of one figure: its section (curves, picture, states) and its stated numbers in full."""
    sec = section.replace(f"]({FIGDIR}/", "](../reproduce/figures/").replace("Data: `reproduce/", "Data: `../reproduce/")
    sec = sec.split("\n", 1)[1].lstrip("\n") if sec.startswith(f"### Figure {n}") else sec
    lines = [f"# Figure {n}", "", "Back to [the report](../REPORT.md).", "", sec, ""]
    rows = {rd: [r for r in rs if r["figure"] == n] for rd, rs in stated.items()}
    if any(rows.values()):
        lines += ["## What the paper states, and the verdicts", ""]
        lines += stated_section(rows)
    return lines



def _f(v, spec=".3g"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def _pct(v):
    return "-" if v is None or not math.isfinite(v) else f"{v:+.1%}"


def _distinct(cases_rd: dict) -> list:
    """[(CaseResult, [figure numbers])] of one reading's cases, each distinct set once, in figure order."""
    seen, out = {}, []
    for n in sorted(SPECS):
        for name in SPECS[n].scenes:
            c = cases_rd.get(name)
            if c is None:
                continue
            if id(c) not in seen:
                seen[id(c)] = (c, [])
                out.append(seen[id(c)])
            if n not in seen[id(c)][1]:
                seen[id(c)][1].append(n)
    return out


def _state_verdict(case, s, stated_by_fig) -> str:
    if s.verdict != "flowing":
        return f"{s.verdict}: {s.reasons[0] if s.reasons else ''}"
    for n in (4, 5, 9, 10):
        if case.scene == f"fig{n}" and n in stated_by_fig:
            H = {4: 20.0, 5: 6.0, 9: 23.0, 10: 14.0}[n]
            off = s.height["0.01"] / H - 1
            return f"flowing; H(1e-2) {off:+.0%} vs the paper's {H:g} ({'agrees' if abs(off) <= H_RTOL else 'disagrees'})"
    return "flowing"


def _errata_cell(s) -> str:
    if not s.errata:
        return "-"
    vals = [(k, v) for k, v in s.errata.items()]
    moved = [(k, max(abs(v["dheight"]), abs(v["dslip_velocity"]))) for k, v in vals if v["verdict"] == "flowing"]
    lost = [k for k, v in vals if v["verdict"] != "flowing"]
    cell = ""
    if moved:
        k, m = max(moved, key=lambda kv: kv[1])
        cell = f"max {m:.0%} ({k})"
    if lost:
        cell += ("; " if cell else "") + f"no flow under {len(lost)} flip(s)"
    return cell


def _packed_cell(s) -> str:
    """The share of the holdup within 1 % of nu_m (and 0.1 %, when any)."""
    sh = s.near_packed or {}
    a, b = sh.get("0.01"), sh.get("0.001")
    if a is None:
        return "-"
    return f"{a:.0%}" + (f" ({b:.0%} within 0.1 %)" if b else "")


def _closure_cell(s) -> str:
    if s.closure_sensitive is None:
        return "-"
    return "sensitive" if s.closure_sensitive else "robust"


def summary_table(cases: dict, stated_figs) -> list:
    lines = ["| figure | case (same set) | reading | state | class | H(1e-2) | mean nu | within 1 % of nu_m | slip | "
             "verdict | erratum choices move H or slip by | closure |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for rd, by in cases.items():
        for case, figs in _distinct(by):
            fig = ", ".join(map(str, figs))
            name = case.scene + (f" (= {', '.join(case.same_as)})" if case.same_as else "")
            if not case.states:
                verdict = short_verdict(case.note)
                lines.append(f"| {fig} | {name} | `{rd}` | - | none | - | - | - | - | {verdict} (census); energy bound: "
                             f"{case.bound['statement']} | - | - |")
                continue
            for i, s in enumerate(case.states):
                lines.append(f"| {fig} | {name} | `{rd}` | {i + 1} | {s.verdict} | {_f(s.height['0.01'], '.4g')} | "
                             f"{_f(s.mean_nu['0.01'])} | {_packed_cell(s)} | {_f(s.slip_velocity, '.4g')} | "
                             f"{_state_verdict(case, s, stated_figs)}"
                             f" | {_errata_cell(s)} | {_closure_cell(s)} |")
    return lines


def counts_table(cases: dict) -> list:
    lines = ["| reading | distinct sets | a flowing state | a near-packed column only | a plug only | "
             "a nonphysical state only | a static column only | no steady state (census) | flowing states (all sets) | "
             "closure-sensitive of those |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for rd, by in cases.items():
        d = _distinct(by)
        c = {v: sum(case.verdict == v for case, _ in d) for v in (*CLASSES, "nothing")}
        fl = [s for case, _ in d for s in case.flowing]
        sens = sum(bool(s.closure_sensitive) for s in fl)
        lines.append(f"| `{rd}` | {len(d)} | {c['flowing']} | {c['near_packed']} | {c['plug']} | {c['nonphysical']} | "
                     f"{c['static']} | "
                     f"{c['nothing']} | {len(fl)} | {sens} |")
    return lines


def stated_section(rows_by: dict) -> list:
    lines = ["| # | figure | statement | paper | reading | ours | criterion | verdict |",
             "|---|---|---|---|---|---|---|---|"]
    ids = [r["id"] for r in next(iter(rows_by.values()))]
    for i in ids:
        for rd, rows in rows_by.items():
            r = next(x for x in rows if x["id"] == i)
            first = rd == next(iter(rows_by))
            lines.append(f"| {i if first else ''} | {r['figure'] if first else ''} | {r['statement'] if first else ''} "
                         f"| {r['paper'] if first else ''} | `{rd}` | {r['ours']} | {r['criterion'] if first else ''} | "
                         f"**{r['verdict']}**" + (f": {r['why']}" if r["why"] else "") + " |")
    return lines + [""] + _stated_counts(rows_by)


def _stated_counts(rows_by: dict) -> list:
    lines = ["| reading | agree | disagree | disagree, proved | not testable |", "|---|---|---|---|---|"]
    for rd, rows in rows_by.items():
        c = {k: sum(r["verdict"] == k for r in rows) for k in ("agrees", "disagrees", "disagrees (proved)",
                                                               "not testable")}
        lines.append(f"| `{rd}` | {c['agrees']} | {c['disagrees']} | {c['disagrees (proved)']} | {c['not testable']} |")
    return lines


def stated_compact(rows_by: dict) -> list:
    """The stated numbers, one row each, the verdict per reading (details on the figure pages)."""
    rds = list(rows_by)
    first = next(iter(rows_by.values()))
    lines = ["| # | figure | statement | paper | " + " | ".join(f"`{rd}`" for rd in rds) + " |",
             "|---|---|---|---|" + "---|" * len(rds)]
    for r0 in first:
        st = r0["statement"] if len(r0["statement"]) <= 90 else r0["statement"][:87] + "..."
        cells = [next(x for x in rows_by[rd] if x["id"] == r0["id"])["verdict"] for rd in rds]
        lines.append(f"| {r0['id']} | [{r0['figure']}]({PAGEDIR}/fig{r0['figure']:02d}.md) | {st} | {r0['paper']} | "
                     + " | ".join(cells) + " |")
    return lines + [""] + _stated_counts(rows_by)


def conclusions_compact(rows_by: dict) -> list:
    """Per conclusion and reading: the verdict with its counts and its one-line reason."""
    rds = list(rows_by)
    lines = ["| conclusion | " + " | ".join(f"`{rd}`" for rd in rds) + " |", "|---|" + "---|" * len(rds)]
    for cid in [r["id"] for r in next(iter(rows_by.values()))]:
        cells = []
        for rd in rds:
            r = next(x for x in rows_by[rd] if x["id"] == cid)
            cell = r["label"] + (f"; at fixed H: {r['verdict_fixed_H']}" if "verdict_fixed_H" in r else "") \
                + (f"; §6's form: {r['label_s6']}" if "label_s6" in r else "")
            cells.append(cell)
        lines.append(f"| [({cid})]({PAGEDIR}/conclusions.md#{cid}) | " + " | ".join(cells) + " |")
    lines += ["", "| reading | supported | contradicted | mixed | disagrees, proved | not testable |",
              "|---|---|---|---|---|---|"]
    for rd, rows in rows_by.items():
        c = {k: sum(r["verdict"] == k for r in rows) for k in ("supported", "contradicted", "mixed",
                                                               "disagrees (proved)", "not testable")}
        lines.append(f"| `{rd}` | {c['supported']} | {c['contradicted']} | {c['mixed']} | {c['disagrees (proved)']} | "
                     f"{c['not testable']} |")
    return lines


def existence_section(scan: dict, png: str) -> list:
    rows = summary_rows(scan)
    bad = contradictions(scan)
    lines = ["The bound needs no solution (`bvp_chute.solve.existence_bound`). P/eps and q_w/w depend on nu "
             "alone, so for a scene:", ""]
    lines += [f"- `{k}`: {v}" for k, v in BOUND_CASES.items() if k != "not_applied"]
    lines += ["", "Where only the wall supplies energy (P/eps < 1 at every nu) K > 0 and w falls monotonically, "
              "so the bulk dissipation is at most w_w max(F2/nu) N0^2/(2 cos alpha) while the wall supplies "
              "N0 q_w: a wall state needs 0 < q_w/w <= max(F2/nu) m/2, hence "
              "m >= m_min = 2 min(q_w/w)/max(F2/nu) when q_w > 0 at every wall state (where q_w changes sign, "
              "q_w/w takes every small positive value and no holdup is excluded). It rests on:", ""]
    lines += [f"- {a}" for a in BOUND_ASSUMPTIONS]
    lines += ["", f"![existence window]({png})", "",
              "| reading | s_hat | bound: alpha window at holdup 8 | no flow at any holdup | m_min range | "
              "solver: flowing at | solver: other converged |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        mm = r["min_holdup_range"]
        lines.append(f"| `{r['reading']}` | {r['s_hat']:g} | {window_text(r['window'])} | {alpha_ranges(r['never']) or '-'} | "
                     f"{'-' if mm is None else f'{mm[0]:.3g}-{mm[1]:.3g}'} | {alpha_ranges(r['flows']) or 'none'} | "
                     f"{', '.join(r['others']) or '-'} |")
    lines += ["", ("Consistency: no flowing state was found where the bound excludes flow."
                   if not bad else "**Contradiction**: flowing states where the bound excludes flow: "
                   + ", ".join(f"{rd} s_hat {sh:g} alpha {a:g}" for rd, sh, a in bad)), ""]
    return lines


def closure_section(cases: dict) -> list:
    lines = [f"Each flowing state re-solved at its holdup with the other radial distributions (warm start, else the "
             f"census, nearest H); closure-sensitive when H(1e-2) or slip moves by more than "
             f"{CLOSURE_SENSITIVE:.0%} or no flowing state is reached.", "",
             "| case | reading | state (H(1e-2)) | " + " | ".join(f"{c}: dH, dslip" for c in OTHER_CLOSURES)
             + " | verdict |", "|---|---|---|" + "---|" * len(OTHER_CLOSURES) + "---|"]
    for rd, by in cases.items():
        for case, _ in _distinct(by):
            for i, s in enumerate(case.states):
                if not s.flowing:
                    continue
                cells = []
                for c in OTHER_CLOSURES:
                    x = s.closures.get(c)
                    cells.append("-" if x is None else (f"{_pct(x['dheight'])}, {_pct(x['dslip_velocity'])}" if x["verdict"] ==
                                                        "flowing" else f"no flow ({x['verdict'] or x['status']})"))
                lines.append(f"| {case.scene} | `{rd}` | {i + 1} ({_f(s.height['0.01'], '.4g')}) | " + " | ".join(cells)
                             + f" | {_closure_cell(s)} |")
    return lines


def stability_section(cases: dict) -> list:
    """Every state of every case with its linear stability (growth rate of the leading discrete eigenvalue,
    how many are unstable), and per case which of its states a chute could show."""
    lines = ["Each state's linear stability (`bvp_chute.studies.stability`: the unsteady balances in the mass "
             "coordinate, derived in `docs/derivation.md` (the unsteady balances), linearised on Chebyshev grids "
             "32/48/64, the growth rate to 1e-5): the growth rate s of the leading discrete eigenvalue in (g/d)^1/2 and the number of "
             "unstable ones. Every stable state has beside its discrete spectrum the free surface's continuum, which "
             "reaches 0 from below (perturbations of the dilute top decay slowly, not exponentially); `unresolved` "
             "means the leading eigenvalue agrees only to 1e-3 (not 1e-5) across the grids (its sign is still shown where it is "
             "certain). The paper reports one profile per case and says nothing of stability.", "",
             "| case | reading | state | class | slip | H(1e-2) | growth rate s | unstable | stable |",
             "|---|---|---|---|---|---|---|---|---|"]
    counts = {}
    for rd, by in cases.items():
        for case, _ in _distinct(by):
            stable_flows = 0
            for i, s in enumerate(case.states):
                sb = s.stability or {}
                failed = sb.get("stability_status") == "failed"
                g = None if failed else sb.get("growth_rate")
                st = sb.get("stable")
                word = "-" if not sb else ("yes" if st else "no" if st is False else "not certain")
                if failed:
                    word = "not computed: " + short_verdict(sb.get("stability_message", ""))
                elif sb.get("stability_status") not in (None, "converged"):
                    word += f" ({sb.get('stability_status')})"
                if st and s.flowing:
                    stable_flows += 1
                lines.append(f"| {case.scene} | `{rd}` | {i + 1} | {s.verdict} | {_f(s.slip_velocity, '.4g')} | "
                             f"{_f(s.height['0.01'], '.4g')} | {'-' if g is None else f'{g:.4g}'} | "
                             f"{'-' if failed else sb.get('unstable_eigenvalues', '-')} | {word} |")
            counts.setdefault(rd, []).append((case.scene, len(case.states), stable_flows))
    lines += [""]
    for rd, rows in counts.items():
        multi = [f"{n} ({k} states, {f} stable flow{'s' if f != 1 else ''})" for n, k, f in rows if k > 1]
        lines.append(f"- `{rd}`: {sum(f for _, _, f in rows)} stable flowing state(s) in {len(rows)} case(s); "
                     f"cases with several states: {', '.join(multi) if multi else 'none'}.")
    return lines


def scheme_vs_stability(rows, cases) -> list:
    """Each state the §5 scheme study has beside its linear stability (the same state: the case of its set
    and reading whose slip agrees to 1e-6): does the scheme reach exactly the stable states?"""
    pairs = []
    for d in rows:
        by = cases.get(d.get("reading"), {})
        case = by.get(d.get("set"))
        slip = d.get("census_slip")
        if case is None or slip is None or d.get("reachable") is None:
            continue
        match = [s for s in case.states if s.stability and math.isfinite(s.slip_velocity)
                 and abs(s.slip_velocity - slip) <= 1e-6 * max(abs(slip), 1.0)]
        if len(match) == 1 and match[0].stability.get("stable") is not None:
            pairs.append((d, match[0].stability["stable"]))
    if not pairs:
        return ["(No state of the scheme study could be matched to a case state.)"]
    same = [p for p in pairs if bool(p[0]["reachable"]) == bool(p[1])]
    odd = [f"{d['set']} `{d['reading']}` slip {_f(d['census_slip'], '.4g')}: "
           f"{'reached' if d['reachable'] else 'not reached'}, {'stable' if st else 'unstable'}" for d, st in pairs
           if bool(d["reachable"]) != bool(st)]
    return [f"Against the linear stability of the same states (previous section): the scheme reaches (with some "
            f"Theta) exactly the linearly stable ones in {len(same)} of {len(pairs)} states"
            + (f"; the others: {'; '.join(odd)}." if odd else ".")
            + " Unreachable means an eigenvalue of the sweep's Jacobian above 1 for every Theta; unstable, a "
              "growth rate above 0: two different operators."]


def errata_section(cases: dict) -> list:
    lines = ["Each open switch of the reading flipped alone, each flowing state re-solved at its holdup from "
             "itself (warm start); the change of H(1e-2) and slip. The erratum numbers are those of the "
             "derivation report (`docs/derivation.md`, §8): " + "; ".join(f"`{k}`: {v}" for k, v in ERRATUM_OF.items())
             + ".", "", "| case | reading | state (H(1e-2)) | flip | erratum | dH | dslip | class after |",
             "|---|---|---|---|---|---|---|---|"]
    for rd, by in cases.items():
        for case, _ in _distinct(by):
            for i, s in enumerate(case.states):
                for k, v in s.errata.items():
                    sw = k.split("=")[0]
                    lines.append(f"| {case.scene} | `{rd}` | {i + 1} ({_f(s.height['0.01'], '.4g')}) | `{k}` | "
                                 f"{ERRATUM_OF[sw].split(' ')[0]} | {_pct(v['dheight'])} | {_pct(v['dslip_velocity'])} | "
                                 f"{v['verdict'] or v['status']} |")
    return lines


def reproduce(target: str, outdir, reading=None, cache_dir=None, quiet: bool = False, jobs: int = 1) -> Path:
    """Run ``target`` ("all", "fig10", "fig09_10", ...) into ``outdir``; returns the report's path.

    ``jobs`` > 1 solves the parameter sets and the existence scans in that many worker
    processes first (they fill the cache the figure modules then read); the report does not
    depend on it.
    """
    numbers = parse_target(target)
    readings = PRESETS if reading is None else (reading,)
    if reading is not None and reading not in PRESETS:
        raise ValueError(f"reading = {reading!r} is not valid; allowed: {', '.join(PRESETS)}")
    outdir = Path(outdir)
    cache = Path(cache_dir) if cache_dir is not None else outdir / CACHEDIR
    t0 = time.perf_counter()
    full = sorted(numbers) == sorted(SPECS)
    n_sets = len({case_of(nm) for n in numbers for nm in SPECS[n].scenes})
    prog = Progress(n_sets * len(readings) + (3 * len(readings) if full else 0), "reproduce", unit="case",
                    quiet=quiet)
    sections = {}
    with executor_for(jobs) as ex:
        cases = solve_sets(numbers, readings, cache, prog, executor=ex)
        scan = scan_existence(readings, cache_dir=cache, progress=lambda m: prog.step(m), executor=ex) \
            if full else None
    for g, group in GROUPS.items():               # a group at a time, its figures in their order
        figs = [n for n in group if n in numbers]
        if figs:
            sections.update(run_group(figs, outdir, reading, cache)["sections"])
    stated = {rd: stated_numbers(cases[rd], SPECS, numbers) for rd in readings}
    if full:
        plot_existence(scan, outdir / FIGDIR / "existence_fig3_walls.png")
    concl = {rd: conclusions(cases[rd], rd, summary_rows(scan) if scan else None, stated[rd]) for rd in readings}
    prog.close()
    seconds = time.perf_counter() - t0
    out = outdir / "REPORT.md"
    lat = outdir / "results" / "lattice.json"
    lattice = json.loads(lat.read_text()) if lat.exists() else None
    walls = walls_run() if full else None          # a few seconds: the census on figures 6 and 9
    scheme = _scheme_rows(cache) if full else None
    (outdir / PAGEDIR).mkdir(parents=True, exist_ok=True)
    for n in numbers:
        runlog.write_text(outdir / PAGEDIR / f"fig{n:02d}.md", "\n".join(wrap_markdown(figure_page(n, sections[n],
                                                                                                 stated))) + "\n")
    runlog.write_text(outdir / PAGEDIR / "conclusions.md", "\n".join(wrap_markdown(conclusions_page(concl))) + "\n")
    return runlog.write_text(out, "\n".join(wrap_markdown(_report(target, numbers, readings, cases, sections, stated,
                                                                  concl, scan, seconds, lattice, walls,
                                                                  scheme))) + "\n")


def _scheme_rows(cache: Path) -> list:
    """The rows of the §5 scheme's stability study (:mod:`bvp_chute.reproduce.scheme_stability`, a few minutes),
    cached in ``cache`` by the model code and the scheme's sources."""
    from .scheme_stability import run as scheme_run
    from .states import code_hash
    pkg = Path(__file__).resolve().parents[1]
    src = "".join((pkg / p).read_text() for p in ("studies/paper_scheme.py", "studies/scheme_stability.py",
                                                   "reproduce/scheme_stability.py"))
    key = hashlib.sha256((code_hash() + src).encode()).hexdigest()[:20]
    path = Path(cache) / f"scheme_stability-{key}.json"
    if path.exists():
        return json.loads(path.read_text())["rows"]
    res = scheme_run()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"rows": res["rows"]}, default=jsonable))
    return json.loads(path.read_text())["rows"]


def _version() -> str:
    try:
        return version("bvp_chute")
    except PackageNotFoundError:
        return "not installed"


def what_the_paper_computed(lattice: dict | None) -> list:
    """The report's opening section: the lattice study's findings (``results/lattice.json`` of the output
    folder, written by ``chute reproduce lattice``), labelled as a hypothesis; or why it is missing."""
    lines = ["## What the paper computed (a hypothesis)", ""]
    if not lattice:
        return lines + ["The lattice study has not been run into this folder (`chute reproduce lattice --out DIR`): "
                        "which combination of the paper's printed alternatives reproduces its stated numbers is not "
                        "answered here.", ""]
    lines += ["Every combination of the switches between derived and printed forms, and of the paper's own parameter "
              "ambiguities, solved by the census against the numbers the paper states (`results/lattice.md`, "
              "`results/lattice.csv`). The combination that reproduces the most of them is the likeliest reading of "
              "what the authors computed among those the printed text allows; that is a hypothesis, not a proof.", ""]
    return lines + list(lattice["summary"]) + [""]


def _report(target, numbers, readings, cases, sections, stated, concl, scan, seconds, lattice=None,
            walls=None, scheme=None) -> list:
    __version__ = _version()
    lines = [f"# The paper verified figure by figure ({'figures 3-19' if target == 'all' else target})", "",
             f"Generated by `chute reproduce {target} --out DIR` (bvp_chute {__version__}, numpy {np.__version__}, "
             f"scipy {scipy.__version__}, Python {platform.python_version()}) on "
             f"{datetime.date.today().isoformat()}; {seconds:.0f} s (solved cases are cached; a rerun only redraws). "
             "Every number below is computed by that run.", "",
             "## At a glance", ""]
    lines += glance_tables(cases, stated, concl, numbers)
    lines += what_the_paper_computed(lattice)
    lines += ["## How to read it", "",
             "- Readings: `derived` (what the derivation decides, the default), `printed` (every computable term as "
             "printed, bulk and wall, (17) read by one solidus rule), `printed_wall` (the wall terms as printed on the "
             "derived bulk; called `printed` in reports before the lattice study) and `paper_fit` (a calibration to "
             "figure 10's stated pair); see `bvp_chute.model.READINGS` and `docs/derivation.md` §7.",
             "- Every converged state is classified `flowing`, `near_packed`, `plug` or `nonphysical` "
             "(`bvp_chute.solve.admissibility`); only flowing states are flows. A `near_packed` state has at least "
             f"{NEAR_PACKED_SHARE:.0%} of its holdup within {NEAR_PACKED_GAPS[0]:.0%} of nu_m (a column of enduring "
             "contacts, not the collisional flow the paper draws): it is reported and drawn, never counted as a flow, "
             "and supports or contradicts no conclusion. A `static` state is a frozen "
             f"column (w below {FROZEN_W:g} at the mass median or at the surface) that the census found and collocation "
             "converges to as a static bed too; it has the census's numbers and is not drawn. The states are the census's "
             "(`bvp_chute.solve.census`: every zero of the wall residual, found by shooting from the free surface, "
             "each polished by collocation), so \"no steady state\" is what the census showed, with its certificate; "
             "where the paper draws a flow and the census has none, the verdict is a disagreement, proved.",
             "- The amount of material: where the paper states the mean nu (figures 4, 5, 9, 10) the holdup is "
             "mean nu x H/d, and the model's H is the output: each (H/d, mean nu) pair is one datum, since mean nu "
             "= holdup/H by construction. Elsewhere the caption's H/d is the target, measured where nu falls to "
             "1e-2 (the headline: at nu = 1e-3 the mean free path is ~100 d, outside any continuum description); "
             "H(1e-3) and H(1e-4) are the spread.",
             "- Distinct parameter sets are solved and counted once: figures 11, 12, 13 are one set, 15 and 16 "
             "one, and fig11_alpha17 = fig17_r0.9 = fig18_s0 = fig19_dhat1.",
             "- The transcription of the paper has no figure data, so a figure is \"reproduced\" here only in what "
             "can be computed: whether its cases have flowing states, the numbers the text states, and the shapes "
             "the text describes. Each figure's page (`figures/figNN.md`) has its curves, picture, every state and "
             "its stated numbers in full.", ""]
    lines += ["## Summary", ""]
    lines += counts_table(cases) + [""]
    lines += summary_table(cases, set(numbers)) + [""]
    lines += ["## Figures", ""]
    lines += [f"- [Figure {n}]({PAGEDIR}/fig{n:02d}.md): {SPECS[n].caption}" for n in numbers] + [""]
    lines += ["## Stated numbers", "", "Criteria are in `bvp_chute/reproduce/stated.py` and were fixed before the "
              "results were seen; the numbers and the criterion of each are on its figure's page.", ""]
    lines += stated_compact(stated) + [""]
    lines += ["## Conclusions (i)-(xii)", "",
              "Each conclusion is tested on the cases it is about (`ABOUT` in `bvp_chute/reproduce/conclusions.py`), "
              "every flowing state or trend sign one piece of evidence; supported / contradicted when all agree / "
              "disagree, mixed otherwise, with the counts. Trends are derivatives by continuation one step either "
              "side of each flowing state ("
              + ", ".join(f"{k} {v[1]:g}{' (relative)' if v[2] == 'rel' else ''}" for k, v in TREND_STEPS.items())
              + ") with the material fixed (for (viii) in the holdup itself); the verdict at fixed H(1e-2), the way "
              f"the paper's figures compare their curves, is beside it on [`{PAGEDIR}/conclusions.md`]"
              f"({PAGEDIR}/conclusions.md), with every number.", ""]
    lines += conclusions_compact(concl) + [""]
    if scan is not None:
        lines += ["## Existence without the solver: the alpha window of figure 3's walls", ""]
        lines += existence_section(scan, f"{FIGDIR}/existence_fig3_walls.png") + [""]
    lines += ["## Stability: which state a chute would show", ""] + stability_section(cases) + [""]
    if scheme is not None:
        from .scheme_stability import section as scheme_section
        lines += ["## The paper's own iteration: which states it can reach", ""] + scheme_section(scheme) + [""]
        lines += scheme_vs_stability(scheme, cases) + [""]
    lines += ["## Robustness to the closure", ""] + closure_section(cases) + [""]
    lines += ["## How much each erratum choice moves the results", ""] + errata_section(cases) + [""]
    if walls is not None:
        lines += ["## Walls: which case each wall can describe", ""] + walls_section(walls) + [""]
    lines += ["## Warnings raised", ""] + warnings_section(cases, scan) + [""]
    return lines


def warnings_section(cases, scan=None) -> list:
    """What the solves behind the report raised (:mod:`bvp_chute.studies.warned`): recorded with each
    case and each existence scan, never shown while they run."""
    lines = ["The Python warnings raised by the solves of this report, counted by category and message (each "
             "case's are in its cached record):", ""]
    for rd, by_name in cases.items():
        distinct = {id(c): c for c in by_name.values()}.values()     # scenes of one set share a CaseResult
        lines.append(f"- {rd}, {len(distinct)} case(s): {summary(merged(*(c.warnings for c in distinct)))}")
    if scan is not None:
        w = scan.get("warnings")
        lines.append("- the existence scan: " + ("not recorded (a cached scan predates the record)" if w is None
                                                 else summary(w)))
    return lines


__all__ = ["ERRATUM_OF", "reproduce"]
