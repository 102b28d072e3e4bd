"""The model against the committed DEM chute flows: every case, every reading, every state.

    python validation/dem/compare.py --out validation/dem [--cache DIR] [--readings derived printed]
    python validation/dem/compare.py --out validation/dem --text-only   # the text from the committed JSON

For each DEM case (``dem_data.ALL_CASES``) the matching model scene is built
(:func:`model_scene`: the holdup from the DEM particle count, the wall mapped as stated in
``WALL_MAPPING``), and under each reading preset every state the census finds
(:func:`bvp_chute.reproduce.states.solve_case`) is recorded with its class (flowing / plug /
nonphysical / static), together with what the multi-start strategy
``bvp_chute.solve(..., search="starts")`` (starts, then continuation in holdup) returns: its status and message
when it fails, and its state when it reaches one the search missed.  On each state the
numbers the DEM analysis reports are measured with the DEM's own definitions
(:func:`state_numbers`) and set next to the DEM's, with relative differences.

Writes ``OUT/data/comparison.csv``, ``OUT/data/comparison.json`` and
``OUT/figures/compare_*.png``, and rewrites the section "Against DEM" of
``validation/REPORT.md`` and the comparison section of ``validation/dem/README.md``
(``--no-text`` leaves them alone).  Nothing is tuned: the scenes are the DEM's parameters.

Heights.  The DEM's eta is measured from the tops of the wall (rod tops, the flat plane,
the tops of the frozen base spheres); the model's eta = 0 is its wall, the surface the
flow spheres rest on, so the model's eta = 0 is placed at the DEM's eta = 0 and the model
carries the full DEM holdup (the small amount below the wall tops, ``holdup_below_eta0``,
included).
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import bvp_chute  # noqa: E402
from bvp_chute import ModelOptions, Scene, SolverOptions, solve  # noqa: E402
from bvp_chute.reproduce.states import StateRecord, cache_key, record, solve_case  # noqa: E402
from bvp_chute.io.runlog import record_edit  # noqa: E402


if str(HERE) not in sys.path:                 # dem_data.py sits beside this script
    sys.path.insert(0, str(HERE))
import dem_data  # noqa: E402
from model_side import (DEFINITIONS, DILUTE_MAX_NU, ORIGIN, QUANTITIES, READINGS,  # noqa: E402
                        ROW_CLASSES, STATE_CLASSES, WALL_MAPPING, dem_numbers, model_scene, s_hat_random,
                        scene_key, state_kind, state_numbers, wall_parameters)

COMMAND = "python validation/dem/compare.py --out validation/dem"


def _rel(a, b):
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return math.nan
    return (a - b) / abs(b)


# -- solving -----------------------------------------------------------------------------
def _same(a, b, rtol=1e-5) -> bool:
    return all(abs(x - y) <= rtol * max(abs(x), abs(y), 1e-12)
               for x, y in ((a.flow_rate, b.flow_rate), (a.slip_velocity, b.slip_velocity), (a.max_nu, b.max_nu)))


def _start_statuses(sol) -> dict:
    """{start: status} of the strategy's own starts (the holdup continuation left out)."""
    return {k: st for k, st, _ in sol.attempts if not str(k).startswith("holdup")}


def _strategy(scene: Scene, reading: str, cache_dir=None) -> tuple:
    """(summary dict, StateRecord or None) of ``bvp_chute.solve`` on the scene, cached like solve_case."""
    sc = scene.with_(model=ModelOptions.preset(reading))
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"{scene.name}-{reading}-strategy-{cache_key(sc, reading, False, False)}.json"
        if path.exists():
            d = json.loads(path.read_text())
            return d["summary"], (None if d["record"] is None else StateRecord(**d["record"]))
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        # the multi-start strategy, beside the census; without its wall-clock budgets, so that what it
        # reaches does not depend on the machine's load
        s = solve(sc, SolverOptions(time_budget=1e6, attempt_seconds=1e6), search="starts")
    starts = _start_statuses(s)
    summary = {"status": s.status, "verdict": s.verdict, "message": s.message, "starts": starts,
               "all_starts_static_bed": bool(starts) and all(v == "static_bed" for v in starts.values())}
    rec = record(s) if s.status == "converged" else None
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"summary": summary, "record": None if rec is None else rec.to_json()},
                                   default=_jsonable))
    return summary, rec


def solve_scene(scene: Scene, reading: str, cache_dir=None) -> dict:
    """Every state of ``scene`` under ``reading``: the census (solve_case), then the strategy.

    Returns {"states": [(StateRecord, source)], "search_note", "strategy": {status, verdict,
    message, starts, all_starts_static_bed}, "bound": the energy bound's statement, "seconds"}.
    """
    t0 = time.perf_counter()
    res = solve_case(scene, reading, extras=False, cache_dir=cache_dir)
    states = [(r, "census") for r in res.states]
    strat, r = _strategy(scene, reading, cache_dir)
    strat = dict(strat)
    if r is not None:
        strat["same_as_search_state"] = any(_same(r, o) for o, _ in states)
        if not strat["same_as_search_state"]:
            states.append((r, f"strategy ({r.guess})"))
    states.sort(key=lambda t: t[0].height["0.01"] if math.isfinite(t[0].height["0.01"]) else math.inf)
    return {"states": states, "search_note": res.note, "strategy": strat, "bound": res.bound["statement"],
            "seconds": time.perf_counter() - t0}


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.10g}"
    return str(v)


def case_rows(name: str, meta: dict, reading: str, scene: Scene, found: dict) -> list[dict]:
    """The comparison rows of one case under one reading (one per state, or one 'none' row)."""
    dem = dem_numbers(meta)
    p = meta["parameters"]
    v = dem_data.variant_of(name)
    drift = dem_data.drift_per_100tau(meta)
    base = {"case": name, "scene": dem_data.scene_of(name), "start": v["start"], "kn": float(p["kn"]),
            "dt": float(p["dt"]), "seed": int(p["seed"]), "box": v["box"],
            "drift_per_100tau": drift["u_rel"], "dem_window": drift["window"],
            "dem_verdict": meta["verdict"], "alpha_deg": float(p["alpha_deg"]),
            "mu": float(p["mu"]), "r": float(p["r"]), "wall": p["wall"], "reading": reading,
            "s_hat": scene.s_hat, "d_hat": scene.d_hat, "r_w": scene.r_w, "mu_w": scene.mu_w,
            "dem_holdup": meta["holdup"], "model_holdup": scene.holdup,
            "strategy_status": found["strategy"]["status"], "strategy_verdict": found["strategy"]["verdict"],
            "energy_bound": found["bound"]}
    rows = []
    for i, (rec, source) in enumerate(found["states"], start=1):
        m = state_numbers(rec)
        row = dict(base, state=i, model_class=rec.verdict, source=source, guess=rec.guess,
                   reason="; ".join(rec.reasons))
        row["model_u_top"] = m["u_top"]
        sb = getattr(rec, "stability", None) or {}
        row["model_stable"] = sb.get("stable")
        row["model_growth_rate"] = sb.get("growth_rate", math.nan) if sb.get("growth_rate") is not None else math.nan
        row["model_H_1e-3"] = m["H_1e-3"]
        row["model_max_nu"] = m["max_nu"]
        for q in QUANTITIES:
            row[f"model_{q}"] = m[q]
            row[f"dem_{q}"] = dem[q]
            row[f"rel_{q}"] = _rel(m[q], dem[q])
        row["dem_u_at_eta0"] = dem["u_at_eta0"]
        rows.append(row)
    if not rows:
        st = found["strategy"]
        why = found["search_note"] or "no state"
        why += f"; strategy solve: {st['status']}: {st['message']}"
        row = dict(base, state=0, model_class="none", source="", guess="", reason=why,
                   model_u_top=math.nan, model_stable=None, model_growth_rate=math.nan,
                   **{"model_H_1e-3": math.nan, "model_max_nu": math.nan})
        for q in QUANTITIES:
            row[f"model_{q}"] = math.nan
            row[f"dem_{q}"] = dem[q]
            row[f"rel_{q}"] = math.nan
        row["dem_u_at_eta0"] = dem["u_at_eta0"]
        rows.append(row)
    return rows


COLUMNS = (["case", "scene", "start", "kn", "dt", "seed", "box", "drift_per_100tau", "dem_window",
            "dem_verdict", "alpha_deg", "mu", "r", "wall", "reading", "s_hat", "d_hat", "r_w", "mu_w",
            "dem_holdup", "model_holdup", "state", "model_class", "source", "guess"]
           + [f"{k}_{q}" for q in QUANTITIES for k in ("model", "dem", "rel")]
           + ["model_u_top", "dem_u_at_eta0", "model_H_1e-3", "model_max_nu", "model_stable", "model_growth_rate",
              "strategy_status",
              "strategy_verdict", "energy_bound", "reason"])


# -- figures -----------------------------------------------------------------------------
_COLOURS = {"derived": "tab:blue", "printed_wall": "tab:orange", "printed": "tab:red", "paper_fit": "tab:green"}


#: the first row of a comparison figure reaches this many times the DEM layer's top (nu > 1e-3); a model
#: state taller than that (its H(1e-2)) runs off it, and a second row then shows every state whole
TALL = 1.6
def _profile_figure(name, case, found_by_reading, path):
    """The DEM profiles with every model state. The first row is scaled to the DEM (to 1.6 times its
    H(1e-3) and its largest u and k): a model state far taller or faster runs off it. When one does, a
    second row shows every state at its own scale, the DEM beside it, so neither side is hidden."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    meta = case["meta"]
    eta = case["eta"]
    dem_top = float(np.nanmax(eta[np.isfinite(case["nu"]) & (case["nu"] > 1e-3)]))
    states = []
    absent = []
    for reading, found in found_by_reading.items():
        if not found["states"]:
            absent.append(reading)
        for i, (rec, _source) in enumerate(found["states"], start=1):
            if rec.profile:                   # a static column: the census's scalars, no profile
                states.append((reading, i, rec))
    top1 = TALL * max(dem_top, 1.0)
    tall = [t for t in states if math.isfinite(t[2].height["0.01"]) and t[2].height["0.01"] > top1]
    nrows = 2 if tall else 1
    fig, axes = plt.subplots(nrows, 3, figsize=(12.5, 5.2 * nrows), squeeze=False)
    panels = (("nu", r"solid fraction $\nu$"), ("u", r"$u/(gd)^{1/2}$"), ("k", r"$k/(gd)$, $k = 3T/2$"))
    for row in range(nrows):
        for ax, (col, label) in zip(axes[row], panels):
            y, se = case[col], case[col + "_se"]
            ok = np.isfinite(y)
            ax.fill_betweenx(eta[ok], (y - 2 * se)[ok], (y + 2 * se)[ok], color="0.75", lw=0)
            ax.plot(y[ok], eta[ok], "k.-", ms=3, lw=1, label="DEM (band: $\\pm$2 s.e.)" if row == 0 else None,
                    zorder=5)
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
            ax.axhline(0.0, color="0.4", lw=0.8, ls=":")
        for reading, i, rec in states:
            pr = rec.profile
            e = np.asarray(pr["eta"])
            flowing = rec.verdict == "flowing"
            style = dict(color=_COLOURS[reading], lw=1.8 if flowing else 1.1, ls="-" if flowing else "--",
                         alpha=1.0 if flowing else 0.7, marker=None if i == 1 else "os^"[(i - 2) % 3],
                         markevery=25, ms=4)
            lab = f"{reading} state {i}: {state_kind(rec.verdict, rec.max_nu)}, H {rec.height['0.01']:.3g}" \
                if row == 0 else None
            axes[row][0].plot(pr["nu"], e, label=lab, **style)
            axes[row][1].plot(pr["u"], e, **style)
            axes[row][2].plot(np.asarray(pr["w"]) ** 2, e, **style)
    # row 1: the DEM's scale
    ok_u = np.isfinite(case["u"]) & (case["n_centres"] > 0.05)
    axes[0][0].set_xlim(0, max(0.7, float(np.nanmax(case["nu"])) * 1.1))
    axes[0][1].set_xlim(0, 1.6 * float(np.nanmax(case["u"][ok_u])) + 0.5)
    axes[0][2].set_xlim(0, 2.0 * float(np.nanmax(case["k"][ok_u])) + 0.1)
    for ax in axes[0]:
        ax.set_ylim(min(-1.0, float(np.nanmin(eta)) - 0.2), top1)
    axes[0][0].set_ylabel(r"$\eta = y/d$ (0: top of the wall)" + "\nscaled to the DEM")
    if tall:
        top2 = max(1.15 * max(t[2].height["0.01"] for t in tall), top1)
        for ax in axes[1]:
            ax.set_ylim(min(-1.0, float(np.nanmin(eta)) - 0.2), top2)
        axes[1][0].set_ylabel(r"$\eta = y/d$" + "\nevery state at its own scale")
        axes[1][0].set_xlim(0, 0.7)
        axes[1][1].text(0.97, 0.03, f"states taller than the first row ({top1:.3g}):\n"
                        + "\n".join(f"{rd} state {i}: H {r.height['0.01']:.3g}" for rd, i, r in tall),
                        transform=axes[1][1].transAxes, ha="right", va="bottom", fontsize=8,
                        bbox=dict(fc="white", ec="0.6", alpha=0.9))
    p = meta["parameters"]
    s_hat = next(iter(found_by_reading.values()))["scene"].s_hat
    d_hat = next(iter(found_by_reading.values()))["scene"].d_hat
    start = meta.get("variant", {}).get("start", "rest")
    fig.suptitle(f"{name}: DEM {meta['verdict']} (profile window {meta['profile_window'][0]:g}-"
                 f"{meta['profile_window'][1]:g}, start {start}); alpha = {p['alpha_deg']:g} deg, r = {p['r']:g}, "
                 f"mu = {p['mu']:g}, holdup {meta['holdup']:.4g}; model wall s_hat = {s_hat:.3g}, "
                 f"d_hat = {d_hat:g}", fontsize=10)
    if absent:
        axes[0][1].text(0.97, 0.97, "no steady model state:\n" + ", ".join(absent), transform=axes[0][1].transAxes,
                        va="top", ha="right", fontsize=9, bbox=dict(fc="white", ec="0.6", alpha=0.9))
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(3, len(labels)), fontsize=8.5, frameon=False)
    nleg = math.ceil(len(labels) / 3)
    fig.tight_layout(rect=(0, (0.04 + 0.035 * nleg) / nrows, 1, 1 - 0.05 / nrows))
    fig.savefig(path, dpi=100)
    plt.close(fig)


_DEM_MARK = {"steady": ("o", "tab:green", "steady"), "transient": ("D", "gold", "transient (no verdict)"),
             "accelerating": ("^", "tab:red", "accelerating"), "stopped": ("s", "k", "stopped")}
#: marker, face colour, edge colour, label of each model state kind
_MODEL_MARK = {"flowing (dense)": ("o", "tab:green", "tab:green", f"flowing, dense (max nu >= {DILUTE_MAX_NU:g})"),
               "flowing (dilute)": ("o", "white", "tab:blue", f"flowing, dilute (max nu < {DILUTE_MAX_NU:g})"),
               "near_packed": ("*", "tab:olive", "tab:olive", "near-packed"),
               "plug": ("X", "0.45", "0.45", "plug"),
               "nonphysical": ("P", "0.65", "0.65", "nonphysical"), "static": ("s", "0.8", "0.8", "static column"),
               "none": ("o", "none", "0.6", "no steady state (census)")}


def _alpha_figure(alpha_range, path):
    """Per bumpy family: the DEM's verdict per angle, and per reading every model state the census finds on
    the 0.5 degree grid (the chosen wall mapping), dense and dilute flowing states apart; several states at
    one angle sit side by side."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fams = list(alpha_range)
    readings = list(next(iter(alpha_range.values()))["model"]) if fams else []
    fig, axes = plt.subplots(len(fams), 1, figsize=(10, 0.6 * (len(readings) + 1) * len(fams) + 2.6), sharex=True)
    axes = np.atleast_1d(axes)
    rows = ["DEM"] + readings
    for ax, fam in zip(axes, fams):
        d = alpha_range[fam]
        for a, v in d["dem"].items():
            mk, c, _ = _DEM_MARK[v]
            ax.plot(float(a), 0, marker=mk, color=c, ms=11, ls="none")
        for j, rd in enumerate(readings, start=1):
            for a, v in d["model"][rd].items():
                kinds = v["kinds"] or ["none"]
                n = len(kinds)
                for k, kind in enumerate(kinds):
                    mk, fc, ec, _ = _MODEL_MARK[kind]
                    x = float(a) + (k - (n - 1) / 2) * min(0.14, 0.4 / n)
                    ax.plot(x, j, marker=mk, mfc=fc, mec=ec, mew=1.6 if kind != "none" else 0.8,
                            ms=9 if kind != "none" else 5, ls="none")
        ax.set_yticks(range(len(rows)))
        ax.set_yticklabels(["DEM"] + [f"model, {r}" for r in readings])
        ax.set_ylim(len(rows) - 0.5, -0.6)
        ax.set_title(f"{fam}: {d['label']}\nmodel: census at the DEM holdup, wall {d['mapping']}", fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    axes[-1].set_xlabel(r"inclination $\alpha$ (deg); model on a 0.5 deg grid, several states at one angle side by side")
    h = [Line2D([], [], marker=m, color=c, ls="none", ms=9, label="DEM " + lab) for m, c, lab in _DEM_MARK.values()]
    h += [Line2D([], [], marker=m, mfc=fc, mec=ec, mew=1.6, ls="none", ms=9, label="model: " + lab)
          for k, (m, fc, ec, lab) in _MODEL_MARK.items()]
    fig.legend(handles=h, loc="lower center", ncol=3, fontsize=8.5, frameon=False)
    fig.tight_layout(rect=(0, 0.14, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- the text: REPORT.md's "## Against DEM" and README.md's comparison section -------------
#: a model number "agrees" with the DEM's within this relative difference: twice the DEM's
#: own systematic error in u from the stiffness check (5 %), and the 10 % it shows in k
AGREE_RTOL = 0.10
REPORT_HEADER = "## Against DEM"
README_HEADER = "## Comparison with the model (`compare.py`)"
_Q_LABEL = {"slip": "slip", "surface_velocity": "surface u", "bulk_nu": "bulk nu", "mean_velocity": "mean u",
            "H": "H(1e-2)"}


def _g(v, fmt=".3g"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def _pct(v):
    return "-" if v is None or not math.isfinite(v) else f"{100 * v:+.0f}%"


def _rows_of(doc, case, rd):
    return [r for r in doc["rows"] if r["case"] == case and r["reading"] == rd]


def _class_cell(r):
    if r["model_class"] != "none":
        st = r.get("model_stable")
        g = r.get("model_growth_rate")
        g = f", s = {g:.3g}" if isinstance(g, float) and math.isfinite(g) else ""
        return r["model_class"] + ("" if st is None else f" ({'stable' if st else 'unstable'}{g})")
    st = r["strategy_status"]
    return f"no steady state (census; the starts: {st})" if st else "no steady state (census)"


def _case_table(doc) -> list[str]:
    qs = list(_Q_LABEL)
    out = ["| case | DEM verdict | who | state | class | " + " | ".join(_Q_LABEL[q] for q in qs) + " |",
           "|---" * (5 + len(qs)) + "|"]
    for case, c in doc["cases"].items():
        d = c["dem"]
        out.append(f"| {case} | {c['dem_verdict']} | DEM | - | - | "
                   + " | ".join(_g(d[q]) for q in qs) + " |")
        for rd in doc["readings"]:
            for r in _rows_of(doc, case, rd):
                cls = _class_cell(r)
                if c["readings"][rd]["strategy"].get("all_starts_static_bed") and r["model_class"] == "none":
                    cls += "; every start a static bed"
                cells = [("-" if r[f"model_{q}"] is None else f"{_g(r[f'model_{q}'])} ({_pct(r[f'rel_{q}'])})")
                         for q in qs]
                out.append(f"| | | `{rd}` | {r['state'] or '-'} | {cls} | " + " | ".join(cells) + " |")
    return out


def _alpha_table(doc) -> list[str]:
    out = []
    for fam, d in doc["alpha_range"].items():
        readings = list(d["model"])
        out += [f"**{fam}** ({d['label']}):", "",
                "| alpha (deg) | DEM | " + " | ".join(f"`{rd}`" for rd in readings) + " |",
                "|---" * (2 + len(readings)) + "|"]
        alphas = sorted({float(a) for rd in readings for a in d["model"][rd]})
        for a in alphas:
            k = f"{a:g}"
            cells = []
            for rd in readings:
                v = d["model"][rd].get(k)
                cells.append("-" if v is None else (", ".join(v["kinds"]) if v["kinds"] else "none"))
            out.append(f"| {k} | {d['dem'].get(k, 'not run')} | " + " | ".join(cells) + " |")
        steady = d["dem_steady_alphas"]
        out += ["", f"DEM steady at alpha = {', '.join(f'{a:g}' for a in steady) or 'none'} deg; the model has a "
                "flowing state at " + "; ".join(
                    f"`{rd}`: {', '.join(f'{a:g}' for a in d['model_flowing_alphas'][rd]) or 'no alpha'}"
                    for rd in readings) + " (of the alphas solved). Overlap of the DEM's steady alphas "
                "with the model's flowing ones: " + "; ".join(
                    f"`{rd}`: {', '.join(f'{a:g}' for a in sorted(set(steady) & set(d['model_flowing_alphas'][rd]))) or 'none'}"
                    for rd in readings) + ".", ""]
    return out


def _scenes(doc) -> dict:
    """{scene: [case, ...]}: the runs of one physical case (replicas differ in stiffness, time step, seed, box
    or start)."""
    out: dict = {}
    for case, c in doc["cases"].items():
        out.setdefault(c["scene"], []).append(case)
    return out


def _runs_table(doc) -> list[str]:
    scenes = _scenes(doc)
    steady_scenes = [sc for sc, names in scenes.items() if any(doc["cases"][n]["dem_verdict"] == "steady"
                                                               for n in names)]
    indep_bumpy = [sc for sc in steady_scenes if doc["cases"][scenes[sc][0]]["wall"] == "random"]
    like = [c for c, v in doc["cases"].items() if v["like_for_like"]["verdict"] == "like for like"]
    mapped = [c for c, v in doc["cases"].items()
              if v["like_for_like"]["verdict"] == "like for like but for the wall mapping"]
    out = [f"{len(doc['cases'])} DEM runs of {len(scenes)} independent scenes (a scene: wall, angle, material and "
           "holdup; its replicas differ in stiffness, time step, seed, box or start). Steady in "
           f"{len(steady_scenes)} scenes, {len(indep_bumpy)} of them on the bumpy base"
           + (" (the crystallised Walton run is one of the others)" if "walton_fig6" in doc["cases"] and
              doc["cases"]["walton_fig6"]["dem_verdict"] == "steady" else "")
           + f". Like for like (the model's wall, a steady DEM flow, a flowing model state with that wall): "
           f"{', '.join(like) or 'none'}; like for like but for the mapped wall of a random base: "
           f"{', '.join(mapped) or 'none'}.", "",
           "| run | scene | start | kn | dt | seed | box | DEM | window (t) | drift of mean u per 100 t | "
           "comparison | why not like for like |",
           "|---" * 12 + "|"]
    for case, c in doc["cases"].items():
        v = c["variant"]
        d = c["drift_per_100tau"]
        w0, w1 = c["profile_window"]
        lf = c["like_for_like"]
        drift = "-" if c["dem_verdict"] == "stopped" else _pct(d.get("u_rel"))
        out.append(f"| {case} | {c['scene']} | {v['start']} | {v['kn']:g} | {v['dt']:g} | {v['seed']} | {v['box']} | "
                   f"{c['dem_verdict']} | {w0:.0f}-{w1:.0f} | {drift} | {lf['verdict']} | "
                   f"{'; '.join(lf['reasons']) or '-'} |")
    return out


def _ts_at(meta_ts, t):
    tt = np.asarray(meta_ts["t"], float)
    uu = np.asarray(meta_ts["u"], float)
    return float(np.interp(t, tt, uu)) if tt[0] <= t <= tt[-1] else math.nan


def replica_rows(doc) -> list[dict]:
    """Each replica against its scene's reference run (start rest, kn and dt as the reference, seed 1996,
    box 1): the mean velocity's time series compared where both have it (t >= 50), and, when both are
    steady, the profile numbers."""
    out = []
    for scene, names in _scenes(doc).items():
        ref = [n for n in names if doc["cases"][n]["variant"] == dem_data.REFERENCE_VARIANT]
        if not ref:
            continue
        ref = ref[0]
        mr = dem_data.load_case(ref)["meta"]
        for n in names:
            if n == ref:
                continue
            m = dem_data.load_case(n)["meta"]
            t_end = min(mr["timeseries"]["t"][-1], m["timeseries"]["t"][-1])
            times = [t for t in (50, 100, 200, 300, 400, 600, 800, 1000, 1500) if t <= t_end]
            series = [(t, _ts_at(mr["timeseries"], t), _ts_at(m["timeseries"], t)) for t in times]
            rel = [abs(b - a) / abs(a) for _t, a, b in series if math.isfinite(a) and math.isfinite(b) and a]
            row = {"scene": scene, "reference": ref, "run": n, "variant": doc["cases"][n]["variant"],
                   "reference_verdict": mr["verdict"], "verdict": m["verdict"],
                   "u_series": [[t, a, b] for t, a, b in series],
                   "u_series_max_rel": max(rel) if rel else None}
            if mr["verdict"] == "steady" and m["verdict"] == "steady":
                for q in ("mean_velocity", "slip_velocity", "surface_velocity", "bulk_nu"):
                    row[f"rel_{q}"] = _rel(m[q], mr[q])
                row["rel_H"] = _rel(m["H"]["nu=0.01"], mr["H"]["nu=0.01"])
            out.append(row)
    return out


def _replica_lines(doc) -> list[str]:
    rows = doc.get("replicas", [])
    if not rows:
        return []
    out = ["", "### Replicas: stiffness, time step, seed, box and start", "",
           "Each run against its scene's reference run (start from rest, kn = 1e5, the reference time step, seed "
           "1996, one box): the mean velocity at common times (the largest relative difference over t = 50, 100, "
           "200, ... where both ran) and, when both are steady, the profile numbers.", "",
           "| run | against | changes | verdicts | mean u at common times (ref -> run) | largest rel. diff. (t >= 50) | "
           "steady numbers (mean u, slip, surface u, bulk nu, H) |", "|---" * 7 + "|"]
    for r in rows:
        v = r["variant"]
        what = ", ".join(f"{k} {v[k]}" for k, dflt in (("kn", 1.0), ("dt", 1.0), ("seed", 1996), ("box", 1),
                                                        ("start", "rest")) if v[k] != dflt)
        ser = "; ".join(f"t {t:g}: {_g(a)} -> {_g(b)}" for t, a, b in r["u_series"][-3:])
        nums = ", ".join(_pct(r.get(f"rel_{q}")) for q in ("mean_velocity", "slip_velocity", "surface_velocity",
                                                          "bulk_nu", "H")) if "rel_H" in r else "-"
        out.append(f"| {r['run']} | {r['reference']} | {what} | {r['reference_verdict']} / {r['verdict']} | {ser} | "
                   f"{_pct(r['u_series_max_rel'])} | {nums} |")
    return out


def _ranges(alphas, step=0.5) -> str:
    """Angles of a 0.5 degree grid as runs: [14.5, 15, 15.5, 17] -> "14.5-15.5, 17"; "none" for none."""
    if not alphas:
        return "none"
    a = sorted(alphas)
    runs, start, prev = [], a[0], a[0]
    for x in a[1:]:
        if abs(x - prev - step) > 1e-9:
            runs.append((start, prev))
            start = x
        prev = x
    runs.append((start, prev))
    return ", ".join(f"{u:g}" if u == v else f"{u:g}-{v:g}" for u, v in runs)


def _model_side_lines(doc) -> list[str]:
    """The mapping study: per DEM case, where the model flows, and how close the closest state comes."""
    out = ["", "### The model side first: where the model flows for each DEM scene", "",
           "`validation/dem/mappings.py` (data/mappings.csv, .json): the census at the DEM's holdup for every "
           "reading, over the wall mappings that can be defended for the DEM's wall (random base: s_hat 0, 0.05, "
           "0.10, 0.15, the hexagonal and the square-lattice value, each with d_hat 0.5, 0.75, 1; rods and sphere "
           "lattice: s_hat 0-0.414, d_hat 0.25-0.5; flat: d_hat 5, 10, 20) at the DEM's angle, and on a 0.5 "
           "degree grid of +-1 degree around it with the chosen mapping and with s_hat = 0. 'How far': the factor "
           "exp(max |ln(model/DEM)|) over slip, surface u, mean u, bulk nu and H(1e-2) (1 would be exact).", "",
           "| run | DEM | flowing at the DEM's angle (reading: mappings) | closest flowing state | its numbers "
           "(slip, surface u, mean u, bulk nu, H) against the DEM's | flowing angles, chosen wall |",
           "|---" * 6 + "|"]
    for case, c in doc["cases"].items():
        ms = c["mappings"]
        by_rd: dict = {}
        for rd, mp in ms["flowing_at_dem_angle"]:
            by_rd.setdefault(rd, []).append(mp)
        fl = "; ".join(f"`{rd}`: {len(v)} of {ms['n_mappings']}" for rd, v in by_rd.items()) or \
            f"none of {ms['n_mappings']} mappings, any reading"
        cl = ms["closest"]
        if cl is None:
            cc, nn = "-", "-"
        else:
            named = cl["mapping"].split(",")[0] if not cl["mapping"].startswith("s_hat=") else ""
            cc = (f"`{cl['reading']}`, s_hat {cl['s_hat']:.3g}{' (' + named + ')' if named else ''}, d_hat "
                  f"{cl['d_hat']:g}: factor {cl['worst_factor']:.3g}")
            nn = ", ".join(f"{_g(cl['numbers'].get(q))}/{_g(ms['dem'].get(q))}" for q in
                           ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "H"))
        ang = "; ".join(f"`{rd}`: {_ranges(v.get('chosen', []))}" for rd, v in ms["angle_flowing"].items())
        out.append(f"| {case} | {c['dem_verdict']} at {c['alpha_deg']:g} | {fl} | {cc} | {nn} | {ang} |")
    out += ["", "Which mappings give a flowing state at the DEM's angle (the label names s_hat; d_hat is the "
            "geometric value unless given):", ""]
    for case, c in doc["cases"].items():
        by_rd: dict = {}
        for rd, mp in c["mappings"]["flowing_at_dem_angle"]:
            by_rd.setdefault(rd, []).append(mp)
        if by_rd:
            out.append(f"- {case}: " + "; ".join(f"`{rd}`: " + ", ".join(f"[{m}]" for m in mps)
                                                for rd, mps in by_rd.items()))
    return out


def _start_lines(doc) -> list[str]:
    """The dense-versus-dilute question put to the particles: runs started from the model's dense state."""
    rows = [r for r in doc.get("replicas", []) if r["variant"]["start"] != "rest"]
    if not rows:
        return []
    out = ["", "### Started from the model's dense state", "",
           "Runs of figures 9-10's scene on the sphere lattice started from a model state (its nu profile as "
           "staggered layers, its u, and Maxwellian fluctuations of its w; `run_case.py --start`) beside the run "
           "from rest:", ""]
    for r in rows:
        m = dem_data.load_case(r["run"])["meta"]
        mr = dem_data.load_case(r["reference"])["meta"]
        st = m.get("initial_state") or {}
        t1 = r["u_series"][-1] if r["u_series"] else None
        out.append(f"- **{r['run']}** (from `{st.get('model_label', r['variant']['start'])}`): DEM {m['verdict']} "
                   f"at t = {m['t_end']:g}, mean u {_g(m['mean_velocity'])}, H {_g(m['H']['nu=0.01'])}, bulk nu "
                   f"{_g(m['bulk_nu'])}; from rest: {mr['verdict']} at t = {mr['t_end']:g}, mean u "
                   f"{_g(mr['mean_velocity'])}, H {_g(mr['H']['nu=0.01'])}, bulk nu {_g(mr['bulk_nu'])}"
                   + (f"; at t = {t1[0]:g} the mean velocities are {_g(t1[1])} (rest) and {_g(t1[2])} (dense start), "
                      f"{_pct(r['u_series_max_rel'])} apart at most over the common times" if t1 else "") + ".")
    return out


def _closest_lines(doc) -> list[str]:
    """Which reading and wall mapping come closest to each steady DEM run (mappings.py), and by how much."""
    out = []
    steady = [c for c, v in doc["cases"].items() if v["dem_verdict"] == "steady"]
    got = [(c, doc["cases"][c]["mappings"]["closest"]) for c in steady]
    with_state = [(c, cl) for c, cl in got if cl is not None]
    none = [c for c, cl in got if cl is None]
    if with_state:
        out.append("- **Closest, steady DEM runs (any reading, any defensible mapping, the DEM's angle):** "
                   + "; ".join(f"{c}: `{cl['reading']}` with {cl['mapping']} (s_hat {cl['s_hat']:.3g}, d_hat "
                               f"{cl['d_hat']:g}), {cl['kind']}, within a factor {cl['worst_factor']:.3g} (slip "
                               f"{_g(cl['numbers']['slip'])} vs {_g(doc['cases'][c]['mappings']['dem']['slip'])}, "
                               f"mean u {_g(cl['numbers']['mean_velocity'])} vs "
                               f"{_g(doc['cases'][c]['mappings']['dem']['mean_velocity'])}, bulk nu "
                               f"{_g(cl['numbers']['bulk_nu'])} vs {_g(doc['cases'][c]['mappings']['dem']['bulk_nu'])})"
                               for c, cl in with_state)
                   + (f". No flowing state at all for {', '.join(none)}." if none else "."))
    else:
        out.append("- **Closest, steady DEM runs:** no steady DEM run has a flowing model state under any reading "
                   "and any of the mappings tried.")
    return out


#: the times at which the model's transient from rest and the DEM runs of its scene are set side by side
TRANSIENT_TIMES = (50, 100, 200, 300, 500, 800, 1000, 1400)


def transient_rows(doc) -> list[dict]:
    """The model's own transient from the DEM's start (validation/dem/transient.py, data/transient.json, at
    the rods runs' holdup) beside every DEM run of figures 9-10's scene that starts from rest (rods and sphere
    lattice): the mean velocity at common times."""
    path = HERE / "data" / "transient.json"
    if not path.is_file():
        return []
    tr = json.loads(path.read_text())["dem"]
    out = []
    for case, v in tr.items():
        s = v["main"]["series"]
        row = {"model_case": case, "model_holdup": v["main"]["holdup"], "model_fate": v["main"].get("landing", {}),
               "times": list(TRANSIENT_TIMES), "model": [], "dem": {}}
        for t in TRANSIENT_TIMES:
            row["model"].append(float(np.interp(t, s["t"], s["mean_velocity"])) if t <= s["t"][-1] else None)
        target = float(v["main"]["holdup"])
        for name, c in doc["cases"].items():
            meta = dem_data.load_case(name)["meta"]
            if (c["variant"] != dem_data.REFERENCE_VARIANT
                    or meta["parameters"]["wall"] not in ("rods", "lattice")
                    or abs(meta["holdup"] - target) > 1e-2 * target):
                continue
            ts = meta["timeseries"]
            row["dem"][name] = {"wall": meta["parameters"]["wall"], "holdup": meta["holdup"],
                                "u": [_ts_at(ts, t) if t <= ts["t"][-1] else None for t in TRANSIENT_TIMES]}
        out.append(row)
    return out


def _transient_lines(doc) -> list[str]:
    rows = doc.get("transients", [])
    if not rows:
        return []
    out = ["", "### From rest: the model's transient beside the particles", "",
           "Mean velocity against time from the DEM's start (at rest): the model's own transient "
           "(`validation/dem/transient.py`, at the rods runs' holdup) and the DEM on rods and on the sphere lattice "
           "(holdups within 0.1 %).", ""]
    for r in rows:
        names = list(r["dem"])
        fate = r["model_fate"].get("fate", "?")
        fate = {"census state": f"lands on the census {r['model_fate'].get('verdict', '')} state",
                "rest": "comes to rest, a packed bed"}.get(fate, fate)
        out += [f"**{r['model_case']}** (model holdup {r['model_holdup']:g}; the model's transient "
                f"{fate}"
                + (f" from t = {r['model_fate']['landed_at']:g}" if r["model_fate"].get("landed_at") is not None else "")
                + "):", "",
                "| t | model | " + " | ".join(f"DEM {r['dem'][n]['wall']} ({n})" for n in names) + " |",
                "|---" * (2 + len(names)) + "|"]
        for k, t in enumerate(r["times"]):
            out.append(f"| {t:g} | {_g(r['model'][k])} | " + " | ".join(_g(r["dem"][n]["u"][k]) for n in names) + " |")
        out.append("")
    return out


def _findings(doc) -> list[str]:
    """Plain statements computed from the rows: agreement, disagreement, what cannot be compared."""
    out = []
    cases = doc["cases"]
    steady = [c for c, v in cases.items() if v["dem_verdict"] == "steady"]
    # the runs that are not steady, their replicas left to the replica table
    moving = [c for c, v in cases.items() if v["dem_verdict"] in ("accelerating", "transient")
              and c == v.get("scene", c)]
    stopped = [c for c, v in cases.items() if v["dem_verdict"] == "stopped"]
    # existence where DEM is steady
    for rd in doc["readings"]:
        fl = [c for c in steady if cases[c]["readings"][rd]["best_class"] == "flowing"]
        other = [f"{c} ({cases[c]['readings'][rd]['best_class']})" for c in steady
                 if cases[c]["readings"][rd]["best_class"] not in ("flowing", "none")]
        n_sc = len({cases[c]["scene"] for c in steady})
        out.append(f"- **Existence, DEM steady ({len(steady)} runs of {n_sc} independent scenes), `{rd}`, the chosen "
                   f"wall:** a flowing model state in "
                   f"{len(fl)} of {len(steady)}" + (f" ({', '.join(fl)})" if fl else "")
                   + (f"; only rejected states in {', '.join(other)}" if other else "")
                   + f"; no steady state (census) in {len(steady) - len(fl) - len(other)}"
                   + (f" (in {sum(cases[c]['readings'][rd]['strategy'].get('all_starts_static_bed', False) for c in steady)}"
                      " of them every start of the multi-start solver collapses to a packed static bed as well)"
                      if any(cases[c]['readings'][rd]['strategy'].get('all_starts_static_bed', False) for c in steady)
                      else "") + ".")
    # numbers where both exist
    agree, disagree = [], []
    for r in doc["rows"]:
        if r["model_class"] != "flowing" or r["dem_verdict"] != "steady":
            continue
        for q in _Q_LABEL:
            rel = r[f"rel_{q}"]
            if rel is None:
                continue
            (agree if abs(rel) <= AGREE_RTOL else disagree).append(
                f"{r['case']} `{r['reading']}` state {r['state']} {_Q_LABEL[q]} {_pct(rel)}")
    if agree or disagree:
        out.append(f"- **Numbers, steady DEM vs flowing model states:** within {AGREE_RTOL:.0%}: "
                   f"{'; '.join(agree) or 'none'}. Beyond: {'; '.join(disagree) or 'none'}.")
    else:
        out.append("- **Numbers, steady DEM vs flowing model states:** none to compare: no steady DEM run has a "
                   "flowing model state under any reading, so no slip, surface velocity or bulk nu of a steady "
                   "DEM flow can be set against a model flow.")
    # the model's states where DEM does not settle
    for c in moving:
        v = cases[c]
        parts = []
        for rd in doc["readings"]:
            rows = [r for r in _rows_of(doc, c, rd) if r["model_class"] != "none"]
            if rows:
                parts.append(f"`{rd}`: " + ", ".join(
                    f"{r['model_class']} (H {_g(r['model_H'])}, bulk nu {_g(r['model_bulk_nu'])}, slip "
                    f"{_g(r['model_slip'])}, mean u {_g(r['model_mean_velocity'])})" for r in rows))
            else:
                parts.append(f"`{rd}`: no steady state (census)")
        d = v["dem"]
        out.append(f"- **{c}: DEM {v['dem_verdict']}, no steady profile to compare.** Over its last window the "
                   f"DEM layer has H {_g(d['H'])}, bulk nu {_g(d['bulk_nu'])}, slip {_g(d['slip'])}, mean u "
                   f"{_g(d['mean_velocity'])} and is still changing; the model: " + "; ".join(parts) + ".")
    for c in stopped:
        v = cases[c]
        parts = []
        for rd in doc["readings"]:
            r = v["readings"][rd]
            parts.append(f"`{rd}`: {r['best_class'] if r['best_class'] != 'none' else 'no steady state (census)'}"
                         + ("; every start a static bed" if r["strategy"].get("all_starts_static_bed") else ""))
        out.append(f"- **{c}: DEM stopped.** The model: " + "; ".join(parts) + ".")
    return out


def report_section(doc) -> str:
    w = doc["wall_mapping"]
    lines = [REPORT_HEADER, "",
             f"Generated by `{doc['command']}` (bvp_chute {doc['bvp_chute_version']}, numpy {doc['numpy']}, scipy "
             f"{doc['scipy']}, Python {doc['python']}) from the committed LAMMPS runs of `validation/dem/data/` "
             "(how they were made: `validation/dem/README.md`), and from nothing else: every number and every "
             "statement below is computed from `validation/dem/data/comparison.json` (and its tables "
             "`comparison.csv`, `mappings.csv`); figures: `validation/dem/figures/compare_*.png`. Nothing is "
             "tuned: each model scene has the DEM case's parameters.", "",
             "### The runs, and what each one compares", ""]
    lines += _runs_table(doc)
    lines += ["", "How the cases are matched.", "",
              "- Amount of material: the holdup from the DEM particle count, N (pi d^3/6)/(Lx Ly d).",
              f"- Walls. Sphere lattice (figures 9-10's scene): {w['lattice']}. Rods (figures 9-10's scene, the "
              f"first runs): {w['rods']}. Flat plane (Walton, figure 6): {w['flat']}. "
              f"Random frozen base: {w['random']}. Here phi = {doc['random_base']['area_fraction']:.4g}: "
              f"s_hat = {doc['random_base']['s_hat_square']:.3g} (chosen), "
              f"{doc['random_base']['s_hat_hexagonal']:.3g} (hexagonal)"
              + "".join(f"; {n}: phi = {v['area_fraction']:.4g}, s_hat = {v['s_hat_square']:.3g}"
                        for n, v in doc["random_base"].get("others", {}).items()) + ".",
              f"- Friction: {doc['model_friction']}.",
              f"- Heights: {doc['height_origin']} (holdup_below_eta0 = "
              f"{doc['holdup_below_eta0_range'][0]:.2g} to {doc['holdup_below_eta0_range'][1]:.2g}.)",
              "- States: " + doc["search"] + "; each state is classed flowing, near_packed, plug, nonphysical or "
              f"static (a frozen column); a flowing state is 'dilute' when its largest nu is below {DILUTE_MAX_NU:g}.",
              "- Numbers measured on the model states with the DEM's definitions: "
              + "; ".join(f"{k}: {v}" for k, v in doc["definitions"].items() if k != "rel_") + ".",
              f"- In the tables a model number carries its relative difference (model - DEM)/|DEM|; "
              f"'agrees' means within {AGREE_RTOL:.0%}, twice the DEM's stiffness error in u (5 %; 10 % in k).",
              "- Drift per 100 t: the slope of a line through the 5-time-unit means of the DEM's mean velocity over "
              "its profile window, times 100, relative to the window's mean."]
    lines += _model_side_lines(doc)
    lines += ["", "### The cases with the chosen wall", ""]
    lines += _case_table(doc)
    lines += ["", "### The alpha range of steady flow (bumpy base)", "",
              "DEM verdict per alpha against every state the census finds on a 0.5 degree grid with the chosen "
              "wall (`figures/compare_alpha_range.png`: dense and dilute flowing states drawn apart).", ""]
    lines += _alpha_table(doc)
    lines += ["### Where the model agrees, where it does not, what cannot be compared", ""]
    lines += _findings(doc)
    lines += _closest_lines(doc)
    wal = doc["cases"].get("walton_fig6")
    if wal is not None:
        got = "; ".join(f"`{rd}`: {wal['readings'][rd]['best_class']}" for rd in doc["readings"])
        lines.append("- **Walton's case** is steady in DEM but crystallised (layers sliding over the flat wall, "
                     f"slip {_g(wal['dem']['slip'])}, mean u {_g(wal['dem']['mean_velocity'])}); its bulk nu and "
                     "slip describe that layered state, not the disordered flow the kinetic theory assumes, so a "
                     "model state there would not be a like-for-like comparison either; the model (wall s_hat = 0, "
                     f"d_hat = 10 as in the paper's figure 6) reaches: {got.replace('none', 'no steady state (census)')}.")
    lines += _replica_lines(doc)
    lines += _start_lines(doc)
    lines += _transient_lines(doc)
    lines += _stability_lines(doc)
    lines += ["", "- **Not compared:** rotational energy (the DEM's k is translational, as the model's); the "
              "surface velocity and H against time for the runs analysed before the height series existed (their "
              "JSON has no `timeseries.H`)."]
    return "\n".join(lines) + "\n"


def _stability_lines(doc) -> list[str]:
    """Per DEM case of figures 9-10's scene: which model state is linearly stable (`derived`), and where the
    model's own transient from the DEM's start goes (data/transient.json, validation/dem/transient.py)."""
    path = HERE / "data" / "transient.json"
    tr = json.loads(path.read_text())["dem"] if path.is_file() else {}
    out = ["", "### Which state is stable, and where the transients go", "",
           "Each model state's linear stability (`chute stability`; `derived`) beside what the model's own transient "
           "does from the DEM's start (at rest, the DEM lattice's nu, w from its initial velocity spread; "
           "`validation/dem/transient.py`, `validation/results/transient.md`) and what the DEM does.", ""]
    for case in doc["cases"]:
        rows = [r for r in _rows_of(doc, case, "derived") if r["model_class"] != "none"]
        if case not in tr or not rows:
            continue
        states = "; ".join(f"state {r['state']} {r['model_class']}, slip {_g(r['model_slip'])}: "
                           + ("stability not computed" if r.get("model_stable") is None else
                              ("stable" if r["model_stable"] else "unstable")
                              + (f" (s = {r['model_growth_rate']:.3g})" if isinstance(r.get("model_growth_rate"), float)
                                 and math.isfinite(r["model_growth_rate"]) else ""))
                           for r in rows)
        land = tr[case]["main"].get("landing", {})
        fate = land.get("fate", tr[case]["main"].get("status"))
        when = land.get("landed_at")
        if fate == "census state" and when is not None:
            words = f"lands on the census {land.get('verdict')} state (within 1e-3 from t = {when:g})"
        elif fate == "rest":
            t_rest = land.get("arrest_time")
            words = ("comes to rest, a packed bed the census does not list"
                     + (f" (the mean velocity extrapolated to 0 at t = {t_rest:.0f})" if t_rest is not None else ""))
        else:
            words = f"ends: {fate}"
        out.append(f"- **{case}** (DEM: {doc['cases'][case]['dem_verdict']}). Model states: {states}. The model's "
                   f"transient from the DEM's start {words}.")
    return out


def readme_section(doc) -> str:
    lines = [README_HEADER, "",
             "```bash",
             doc["command"] + "        # model states of every case under each reading",
             "```", "",
             "writes `data/comparison.csv` / `data/comparison.json` (per case x reading x state: class, slip, "
             "surface velocity, mean velocity, bulk nu, mean nu, H(1e-2), flow rate, next to the DEM numbers, with "
             "relative differences; per run its scene, start, kn, dt, seed, box and drift per 100 time units), "
             "`data/mappings.csv` / `data/mappings.json` (the model side first: the census over the defensible wall "
             "mappings and a 0.5 degree angle grid, every reading; `mappings.py`), `figures/compare_NAME.png` (the "
             "DEM profiles with +-2 s.e. bands and every model state: solid flowing, dashed otherwise; a second row "
             "at the states' own scale when one is far taller than the DEM layer) and "
             "`figures/compare_alpha_range.png` (dense and dilute flowing states apart), "
             "and rewrites the section \"Against DEM\" at the end of `validation/REPORT.md` and this section. "
             "`--cache DIR` (outside the repository) keeps the solved cases; `tests/test_dem_compare.py` "
             "checks the committed files, the text against comparison.json, and re-solves one state per wall class. The wall mapping and the height origin are "
             "in `model_side.py` (`WALL_MAPPING`, `ORIGIN`) and in the report.", "",
             "What each run compares (computed from the data; the full section with the numbers is "
             "`validation/REPORT.md`, \"Against DEM\"):", ""]
    lines += _runs_table(doc)
    lines += ["", "In short:", ""]
    lines += _findings(doc)
    lines += _closest_lines(doc)
    return "\n".join(lines) + "\n"


def replace_section(path: Path, header: str, body: str) -> None:
    """Put ``body`` (starting with ``header``) in place of the section ``header`` (to the next
    section of the same level, or the end), or append it; the rest of the file is kept."""
    text = path.read_text()
    level = header.split(" ")[0] + " "
    i = text.find("\n" + header + "\n")
    if i < 0:
        new = text.rstrip("\n") + "\n\n" + body
    else:
        j = i + 1 + len(header)
        nxt = [k for k in (text.find("\n" + level, j),) if k >= 0]
        rest = text[nxt[0] + 1:] if nxt else ""
        new = text[:i + 1] + body + ("\n" + rest if rest else "")
    path.write_text(new)


def write_text(doc, report=None, readme=None) -> None:
    if report is not None:
        # REPORT.md keeps every line short (issue 22): the section's prose wrapped like the report's
        from bvp_chute.reproduce.report import wrap_markdown
        replace_section(Path(report), REPORT_HEADER, "\n".join(wrap_markdown(report_section(doc).split("\n"))))
        # REPORT.md is chute reproduce's file: its run record learns the new checksum, so the
        # next reproduce rewrites it instead of moving it aside as a file chute did not write
        record_edit(Path(report), "python validation/dem/compare.py")
    if readme is not None:
        replace_section(Path(readme), README_HEADER, readme_section(doc))


# -- what each case compares ------------------------------------------------------------
def _drawn(name: str) -> bool:
    """Whether a case gets its own comparison figure: every run but the stiffness and time-step
    replicas (their scene's figure is the reference run's)."""
    v = dem_data.variant_of(name)
    return v["kn"] == 1.0 and v["dt"] == 1.0


def like_for_like(name: str, meta: dict, case: dict) -> dict:
    """Whether a DEM case compares like for like with the model, and if not, why (computed, not stated):

    * the wall: the sphere lattice is the model's wall (save the spheres trapped in its holes); the rods
      and the random base are not (a mapped wall), nor is Walton's flat plane (d_hat = 10 stands for it);
    * the DEM state: steady (and for how long past the first steady pass), or not;
    * the model: a flowing state at the DEM's angle with the chosen mapping under some reading, or only
      with another mapping (mappings.py), or none.
    """
    wall = meta["parameters"]["wall"]
    reasons = []
    trapped = meta.get("spheres_below_eta0")
    if wall == "lattice":
        wall_text = "the model's wall (figure 1's spheres in three dimensions)"
        if trapped is not None:
            wall_text += f"; {trapped:.3g} of {meta['n_flow']} flow spheres have their centres below the wall tops"
    elif wall == "rods":
        wall_text = "not the model's wall: rods across the flow (no cross-stream roughness, nothing trapped)"
        reasons.append("rods, not the model's wall")
    elif wall == "random":
        wall_text = ("a mapped wall: a random base has no single s_hat (0 to "
                     f"{s_hat_random(float(meta['base_area_fraction'])):.3g} tried)")
        reasons.append("random base, mapped wall")
    else:
        wall_text = "a mapped wall: a flat plane as d_hat = 10, s_hat = 0; the DEM bed crystallised"
        reasons.append("flat wall, crystallised DEM bed")
    if meta["verdict"] == "steady":
        fs = meta.get("first_steady_t")
        w0, w1 = meta["profile_window"]
        if fs is not None and w1 - fs >= 300 - 1e-6:
            dem_text = f"steady from t = {fs:g}, averaged over {w1 - w0:g} time units after it"
        else:
            dem_text = f"steady, judged on one window of {w1 - w0:g} time units (not continued past it)"
            reasons.append("steady window not continued 300 time units")
    else:
        dem_text = f"{meta['verdict']} (no steady profile)"
        reasons.append(f"DEM {meta['verdict']}")
    ms = case["mappings"]
    chosen = [rd for rd, r in case["readings"].items() if "flowing" in r["classes"]]
    others = sorted({rd for rd, _m in ms["flowing_at_dem_angle"]})
    if chosen:
        model_text = "a flowing state with the chosen wall under " + ", ".join(f"`{r}`" for r in chosen)
    elif others:
        model_text = ("no flowing state with the chosen wall; flowing with another mapping under "
                      + ", ".join(f"`{r}`" for r in others))
        reasons.append("model flows only with another wall mapping")
    else:
        model_text = f"no flowing state at the DEM's angle under any reading or any of {ms['n_mappings']} mappings"
        reasons.append("no flowing model state")
    verdict = ("like for like" if not reasons else
               "like for like but for the wall mapping" if reasons == ["random base, mapped wall"] else
               "not like for like")
    return {"verdict": verdict, "reasons": reasons, "wall": wall_text, "dem": dem_text, "model": model_text}


# -- main --------------------------------------------------------------------------------
def _best_class(found) -> str:
    cl = [r.verdict for r, _ in found["states"]]
    for c in STATE_CLASSES:
        if c in cl:
            return c
    return "none"


def main(outdir=HERE, readings=READINGS, cache_dir=None, progress=print, report=None, readme=None) -> dict:
    """Solve every DEM case's model scene under ``readings``; write the CSV, JSON and figures.

    Returns the JSON document (also written to ``outdir/data/comparison.json``).  ``report``
    and ``readme``: files whose comparison section is rewritten (:func:`write_text`).
    """
    outdir = Path(outdir)
    readings = tuple(readings)
    for rd in readings:
        if rd not in READINGS:
            raise ValueError(f"reading = {rd!r} is not valid; allowed: {', '.join(READINGS)}")
    (outdir / "data").mkdir(parents=True, exist_ok=True)
    (outdir / "figures").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    memo: dict = {}

    def get(scene, reading):
        key = (scene_key(scene), reading)
        if key not in memo:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                memo[key] = solve_scene(scene, reading, cache_dir)
            f = memo[key]
            if progress:
                progress(f"  alpha {scene.alpha_deg:g} mu {scene.mu:g} s_hat {scene.s_hat:.3g} holdup "
                         f"{scene.holdup:.4g} {reading}: {len(f['states'])} state(s) "
                         f"[{', '.join(r.verdict for r, _ in f['states'])}], strategy {f['strategy']['status']}, "
                         f"{f['seconds']:.0f} s")
        return memo[key]

    rows, cases = [], {}
    for name in dem_data.ALL_CASES:
        case = dem_data.load_case(name)
        meta = case["meta"]
        if progress:
            progress(f"{name} (DEM {meta['verdict']})")
        by_reading = {}
        for rd in readings:
            sc = model_scene(meta, reading=rd)
            f = get(sc, rd)
            by_reading[rd] = dict(f, scene=sc)
            rows += case_rows(name, meta, rd, sc, f)
        drift = dem_data.drift_per_100tau(meta)
        cases[name] = {"dem_verdict": meta["verdict"], "wall": meta["parameters"]["wall"],
                       "alpha_deg": float(meta["parameters"]["alpha_deg"]),
                       "scene": dem_data.scene_of(name), "variant": dem_data.variant_of(name),
                       "drift_per_100tau": drift, "profile_window": meta["profile_window"],
                       "first_steady_t": meta.get("first_steady_t"), "t_end": meta["t_end"],
                       "spheres_below_eta0": meta.get("spheres_below_eta0"), "n_flow": meta["n_flow"],
                       "model_wall": wall_parameters(meta), "dem": dem_numbers(meta),
                       "readings": {rd: {"best_class": _best_class(by_reading[rd]),
                                         "n_states": len(by_reading[rd]["states"]),
                                         "classes": [r.verdict for r, _ in by_reading[rd]["states"]],
                                         "strategy": by_reading[rd]["strategy"],
                                         "search_note": by_reading[rd]["search_note"],
                                         "energy_bound": by_reading[rd]["bound"]} for rd in readings}}
        if _drawn(name):
            _profile_figure(name, case, by_reading, outdir / "figures" / f"compare_{name}.png")

    # the model side first: every DEM scene over the defensible wall mappings and a 0.5 degree angle grid
    # (the census alone: seconds), all four readings
    import mappings as mapping_study           # beside this script; it uses this module's scene helpers
    mdoc = mapping_study.run(progress=None)
    mapping_study.write(mdoc, outdir)
    msum = {c["case"]: mapping_study.summary(c) for c in mdoc["cases"]}
    for name in cases:
        cases[name]["mappings"] = msum[name]
        cases[name]["like_for_like"] = like_for_like(name, dem_data.load_case(name)["meta"], cases[name])

    # the alpha range of steady flow: DEM verdict per alpha against the census per 0.5 degree
    alpha_range = {}
    by_case = {c["case"]: c for c in mdoc["cases"]}
    for fam, names in dem_data.SWEEPS.items():
        meta0 = dem_data.load_case(names[0])["meta"]
        p = meta0["parameters"]
        dem = {f"{dem_data.load_case(n)['meta']['parameters']['alpha_deg']:g}": dem_data.load_case(n)["meta"]["verdict"]
               for n in names}
        model = {rd: {} for rd in mdoc["readings"]}
        seen = set()
        for n in names:
            for pt in by_case[n]["points"]:
                if pt["grid"] != "angle" or pt["mapping"] != "chosen":
                    continue
                e = model[pt["reading"]].setdefault(f"{pt['alpha_deg']:g}", {"classes": [], "kinds": [],
                                                                              "max_nu": []})
                key = (pt["reading"], pt["alpha_deg"], pt["state"])
                if pt["model_class"] != "none" and key not in seen:
                    seen.add(key)
                    e["classes"].append(pt["model_class"])
                    e["kinds"].append(state_kind(pt["model_class"], pt["numbers"].get("max_nu")))
                    e["max_nu"].append(pt["numbers"].get("max_nu"))
        for rd in model:
            for e in model[rd].values():
                e["class"] = next((c for c in STATE_CLASSES if c in e["classes"]), "none")
            model[rd] = dict(sorted(model[rd].items(), key=lambda kv: float(kv[0])))
        steady = sorted(float(a) for a, v in dem.items() if v == "steady")
        alpha_range[fam] = {
            "label": f"bumpy base d_hat = 1, r = r_w = {p['r']:g}, mu = mu_w = {p['mu']:g}, holdup {meta0['holdup']:g}",
            "mapping": f"s_hat = {wall_parameters(meta0)['s_hat']:.3g} (chosen)",
            "dem": dem, "dem_steady_alphas": steady, "model": model,
            "model_flowing_alphas": {rd: sorted(float(a) for a, v in model[rd].items() if "flowing" in v["classes"])
                                     for rd in model}}
    _alpha_figure(alpha_range, outdir / "figures" / "compare_alpha_range.png")

    with open(outdir / "data" / "comparison.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=COLUMNS)
        wr.writeheader()
        for r in rows:
            wr.writerow({k: _fmt(r[k]) for k in COLUMNS})
    import scipy
    doc = {
        "command": COMMAND,
        "readings": list(readings),
        "bvp_chute_version": bvp_chute.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
        "python": platform.python_version(),
        "wall_mapping": WALL_MAPPING, "height_origin": ORIGIN, "definitions": DEFINITIONS,
        "model_friction": "mu = mu_w as in the DEM case (the model's frictional terms on for mu > 0, off for mu = 0)",
        "search": "bvp_chute.reproduce.states.solve_case (the census, extras off) plus "
                  "bvp_chute.solve(search='starts') (starts and holdup continuation)",
        "classes": list(ROW_CLASSES),
        "random_base": _random_base(),
        "holdup_below_eta0_range": [min(dem_data.load_case(n)["meta"]["holdup_below_eta0"] for n in dem_data.ALL_CASES),
                                    max(dem_data.load_case(n)["meta"]["holdup_below_eta0"] for n in dem_data.ALL_CASES)],
        "rows": [{k: (None if isinstance(r[k], float) and not math.isfinite(r[k]) else r[k]) for k in COLUMNS}
                 for r in rows],
        "cases": cases, "alpha_range": alpha_range,
        "mapping_study": {"command": mdoc["command"], "readings": mdoc["readings"],
                          "angle_offsets": mdoc["angle_offsets"], "definitions": mdoc["definitions"]},
        "seconds": time.perf_counter() - t0,
    }
    doc["replicas"] = replica_rows(doc)
    doc["transients"] = transient_rows(doc)
    doc = dem_data.clean_json(doc)
    (outdir / "data" / "comparison.json").write_text(json.dumps(doc, indent=1, default=_jsonable) + "\n")
    write_text(doc, report, readme)
    return doc


def _jsonable(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return str(v)


def _random_base() -> dict:
    """The random base of the reference seed (one base: every seed-1996 run of one box size has it), and the
    others (another seed or box) with their own area fractions; each run's model wall uses its own."""
    random = [n for n in dem_data.ALL_CASES if dem_data.load_case(n)["meta"]["parameters"]["wall"] == "random"]
    ref = [n for n in random if dem_data.variant_of(n)["seed"] == 1996 and dem_data.variant_of(n)["box"] == 1]
    phis = sorted({dem_data.load_case(n)["meta"]["base_area_fraction"] for n in ref})
    if len(phis) != 1:
        raise ValueError(f"random bases of the reference seed with area fractions {phis}: expected one")
    others = {n: dem_data.load_case(n)["meta"]["base_area_fraction"] for n in random if n not in ref}
    return {"area_fraction": phis[0], "s_hat_square": s_hat_random(phis[0]),
            "s_hat_hexagonal": s_hat_random(phis[0], "hexagonal"),
            "others": {n: {"area_fraction": v, "s_hat_square": s_hat_random(v)} for n, v in others.items()}}


def _cli(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(HERE), help="folder for data/ and figures/ (default: this folder)")
    ap.add_argument("--readings", nargs="+", default=list(READINGS), choices=list(READINGS))
    ap.add_argument("--cache", default=None, help="cache folder of the solved cases (outside the repository)")
    ap.add_argument("--report", default=str(ROOT / "validation" / "REPORT.md"),
                    help="report whose section 'Against DEM' is rewritten (default: validation/REPORT.md)")
    ap.add_argument("--readme", default=str(HERE / "README.md"), help="README whose comparison section is rewritten")
    ap.add_argument("--no-text", action="store_true", help="do not touch the report or the README")
    ap.add_argument("--text-only", action="store_true",
                    help="only rewrite the two text sections from the committed data/comparison.json")
    a = ap.parse_args(argv)
    report, readme = (None, None) if a.no_text else (a.report, a.readme)
    if a.text_only:
        write_text(json.loads((Path(a.out) / "data" / "comparison.json").read_text()), report, readme)
        return
    doc = main(a.out, a.readings, a.cache, report=report, readme=readme)
    print(f"done in {doc['seconds']:.0f} s")


if __name__ == "__main__":
    _cli()
