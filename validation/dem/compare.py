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
from bvp_chute.solve.admissibility import CLASSES  # noqa: E402


if str(HERE) not in sys.path:                 # dem_data.py sits beside this script
    sys.path.insert(0, str(HERE))
import dem_data  # noqa: E402

COMMAND = "python validation/dem/compare.py --out validation/dem"
#: the readings of the comparison (the DEM runs were compared before the fully printed reading existed)
READINGS = ("derived", "printed_wall", "paper_fit")
#: the model's alpha grid of the steady-range comparison (both bumpy families)
ALPHA_GRID = (12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 24.0)
#: bumpy-base wall spacings tried besides the chosen one (sensitivity of the mapping), and where
SENSITIVITY_S_HATS = (0.0, "hexagonal")
SENSITIVITY_CASES = ("bumpy_mu0.1_a20",)
#: the flat wall of Walton's case as the paper models it (figure 6 caption and §6)
FLAT_WALL = {"s_hat": 0.0, "d_hat": 10.0}
#: the DEM numbers compared (DEM JSON key -> comparison name); each is measured on the model
#: state with the DEM's definition (state_numbers)
QUANTITIES = ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "mean_nu", "H", "flow_rate")
STATE_CLASSES = tuple(CLASSES) + ("static",)
ROW_CLASSES = STATE_CLASSES + ("none",)

WALL_MAPPING = {
    "rods": ("d_hat = d/sigma = 0.5 (rods of diameter sigma = 2 d) and s_hat = s/sigma = 0.414 "
             "(gaps s = 0.414 sigma), as the case states them; the rods have figure 1's section in every x-z plane, "
             "so the model's two-dimensional wall geometry is matched exactly; r_w and mu_w = 0 "
             "from the case"),
    "flat": ("s_hat = 0, d_hat = 10, as the paper models Walton's flat frictional wall for "
             "figure 6 ('wall particles ten times smaller than the flow particles, tightly "
             "packed'); r_w = 0.85, mu_w = 0.4 from the case"),
    "random": ("d_hat = 1 (base spheres of the flow spheres' size); s_hat = (pi/(4 phi))^1/2 - 1 "
               "from the base's area fraction phi: the gap of the square lattice with the "
               "same number of base spheres per area, so that figure 1's section along the "
               "flow has the DEM base's mean pitch (the hexagonal-lattice gap "
               "(pi/(2 sqrt3 phi))^1/2 - 1 and touching spheres, s_hat = 0, are tried as a "
               "sensitivity); r_w = r and mu_w = mu from "
               "the case (the base spheres are the flow spheres' material)"),
}
ORIGIN = ("eta = 0 at the tops of the wall in both: the DEM's eta is measured from the rod "
          "tops, the flat plane, or the tops of the frozen base spheres; the model's eta = 0 "
          "is its wall (the surface the flow rests on). The model holds the full DEM holdup, "
          "the DEM's holdup_below_eta0 (material in the grooves or pockets) included.")
DEFINITIONS = {
    "slip": "model: u at eta = 0 (the slip (49)); DEM: mean u of the first layer (centres within "
            "1 d above the lowest occupied centre height). The DEM's u(eta = 0) is given too "
            "(dem_u_at_eta0).",
    "surface_velocity": "nu-weighted mean of u over [H - 1, H], H = H(1e-2) (the DEM's 'spheres "
                        "with centres in [H - 1, H]'); the model's u at the top of its domain "
                        "is model_u_top",
    "mean_velocity": "flow rate / holdup (the DEM's centre-of-mass velocity)",
    "bulk_nu": "mean nu over 0.25 H <= eta <= 0.75 H, H = H(1e-2)",
    "mean_nu": "holdup / H(1e-2)",
    "H": "H(nu = 1e-2): the height where nu falls to 1e-2",
    "flow_rate": "int nu u d(eta); DEM: holdup x mean velocity",
    "rel_": "(model - DEM)/|DEM|",
}


# -- scenes ------------------------------------------------------------------------------
def s_hat_random(area_fraction: float, lattice: str = "square") -> float:
    """s_hat of a random base of area fraction phi: the gap of the equal-density lattice."""
    if lattice == "square":
        return math.sqrt(math.pi / (4.0 * area_fraction)) - 1.0
    if lattice == "hexagonal":
        return math.sqrt(math.pi / (2.0 * math.sqrt(3.0) * area_fraction)) - 1.0
    raise ValueError(f"lattice = {lattice!r} is not valid; allowed: square, hexagonal")


def wall_parameters(meta: dict, s_hat=None) -> dict:
    """The model's wall (s_hat, d_hat, r_w, mu_w) for a DEM case's wall (``WALL_MAPPING``)."""
    p = meta["parameters"]
    wall = p["wall"]
    if wall == "rods":
        out = {"s_hat": float(p["s_hat"]), "d_hat": float(p["d_hat"])}
    elif wall == "flat":
        out = dict(FLAT_WALL)
    elif wall == "random":
        phi = float(meta["base_area_fraction"])
        if s_hat is None:
            s = s_hat_random(phi)
        elif s_hat == "hexagonal":
            s = s_hat_random(phi, "hexagonal")
        else:
            s = float(s_hat)
        out = {"s_hat": s, "d_hat": float(p["d_hat"])}
    else:
        raise ValueError(f"wall = {wall!r} is not valid; allowed: {', '.join(WALL_MAPPING)}")
    out.update(r_w=float(p["r_w"]), mu_w=float(p["mu_w"]))
    return out


def model_scene(meta: dict, alpha_deg=None, s_hat=None, reading: str = "derived") -> Scene:
    """The model scene of a DEM case: its parameters, its particle-count holdup, the mapped wall."""
    p = meta["parameters"]
    w = wall_parameters(meta, s_hat)
    return Scene(alpha_deg=float(p["alpha_deg"] if alpha_deg is None else alpha_deg), r=float(p["r"]),
                 r_w=w["r_w"], mu=float(p["mu"]), mu_w=w["mu_w"], s_hat=w["s_hat"], d_hat=w["d_hat"],
                 holdup=float(meta["holdup"]), model=ModelOptions.preset(reading),
                 name=f"dem_{meta['name']}")


def scene_key(scene: Scene) -> tuple:
    return tuple(round(float(getattr(scene, f)), 12) for f in
                 ("alpha_deg", "r", "r_w", "mu", "mu_w", "s_hat", "d_hat", "holdup"))


# -- numbers on a state ------------------------------------------------------------------
def _grid_mean(eta, f, a, b, n=2001):
    x = np.linspace(a, b, n)
    return float(np.trapezoid(np.interp(x, eta, f), x) / (b - a))


def state_numbers(rec) -> dict:
    """The DEM analysis' numbers measured on one model state (a StateRecord), DEM definitions."""
    pr = rec.profile or {}
    H = rec.height["0.01"]
    out = {"slip": rec.slip_velocity, "u_top": rec.surface_velocity, "flow_rate": rec.flow_rate, "H": H,
           "H_1e-3": rec.height["0.001"], "holdup": rec.holdup, "max_nu": rec.max_nu, "wall_nu": rec.wall_nu,
           "mean_velocity": rec.flow_rate / rec.holdup, "mean_nu": rec.holdup / H if H > 0 else math.nan,
           "bulk_nu": math.nan, "surface_velocity": math.nan}
    if "eta" not in pr:           # a static column: the census's scalars, no profile to measure
        return out
    eta, u, nu = (np.asarray(pr[k], dtype=float) for k in ("eta", "u", "nu"))
    if math.isfinite(H) and H > 1.0 and eta[-1] >= H - 1e-9:
        out["bulk_nu"] = _grid_mean(eta, nu, 0.25 * H, 0.75 * H)
        x = np.linspace(H - 1.0, H, 2001)
        nux = np.interp(x, eta, nu)
        out["surface_velocity"] = float(np.trapezoid(nux * np.interp(x, eta, u), x) / np.trapezoid(nux, x))
    return out


def dem_numbers(meta: dict) -> dict:
    return {"slip": meta["slip_velocity"], "u_at_eta0": meta["u_at_eta0"],
            "surface_velocity": meta["surface_velocity"], "mean_velocity": meta["mean_velocity"],
            "bulk_nu": meta["bulk_nu"], "mean_nu": meta["mean_nu"], "H": meta["H"]["nu=0.01"],
            "H_1e-3": meta["H"]["nu=0.001"], "flow_rate": meta["holdup"] * meta["mean_velocity"],
            "holdup": meta["holdup"]}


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
    base = {"case": name, "dem_verdict": meta["verdict"], "alpha_deg": float(p["alpha_deg"]),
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


COLUMNS = (["case", "dem_verdict", "alpha_deg", "mu", "r", "wall", "reading", "s_hat", "d_hat", "r_w", "mu_w",
            "dem_holdup", "model_holdup", "state", "model_class", "source", "guess"]
           + [f"{k}_{q}" for q in QUANTITIES for k in ("model", "dem", "rel")]
           + ["model_u_top", "dem_u_at_eta0", "model_H_1e-3", "model_max_nu", "model_stable", "model_growth_rate",
              "strategy_status",
              "strategy_verdict", "energy_bound", "reason"])


# -- figures -----------------------------------------------------------------------------
_COLOURS = {"derived": "tab:blue", "printed_wall": "tab:orange", "printed": "tab:red", "paper_fit": "tab:green"}


def _profile_figure(name, case, found_by_reading, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    meta = case["meta"]
    fig, axes = plt.subplots(1, 3, figsize=(12.5, 5.2), sharey=True)
    eta = case["eta"]
    panels = (("nu", r"solid fraction $\nu$"), ("u", r"$u/(gd)^{1/2}$"), ("k", r"$k/(gd)$, $k = 3T/2$"))
    for ax, (col, label) in zip(axes, panels):
        y, se = case[col], case[col + "_se"]
        ok = np.isfinite(y)
        ax.fill_betweenx(eta[ok], (y - 2 * se)[ok], (y + 2 * se)[ok], color="0.75", lw=0)
        ax.plot(y[ok], eta[ok], "k.-", ms=3, lw=1, label="DEM (band: $\\pm$2 s.e.)")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    top = float(np.nanmax(eta[np.isfinite(case["nu"]) & (case["nu"] > 1e-3)])) + 2.0
    absent = []
    for reading, found in found_by_reading.items():
        if not found["states"]:
            absent.append(reading)
            continue
        for i, (rec, _source) in enumerate(found["states"], start=1):
            pr = rec.profile
            if not pr:                        # a static column: the census's scalars, no profile
                continue
            e = np.asarray(pr["eta"])
            flowing = rec.verdict == "flowing"
            # flowing solid, rejected dashed; a reading's second and later states carry markers
            style = dict(color=_COLOURS[reading], lw=1.8 if flowing else 1.1, ls="-" if flowing else "--",
                         alpha=1.0 if flowing else 0.7, marker=None if i == 1 else "os^"[(i - 2) % 3],
                         markevery=25, ms=4)
            lab = f"{reading} state {i}: {rec.verdict}"
            axes[0].plot(pr["nu"], e, label=lab, **style)
            axes[1].plot(pr["u"], e, **style)
            axes[2].plot(np.asarray(pr["w"]) ** 2, e, **style)
            top = max(top, min(float(e[-1]), 1.3 * rec.height["0.01"] if math.isfinite(rec.height["0.01"]) else 0))
    top = min(top, 60.0)
    for ax in axes:
        ax.set_ylim(min(-1.0, float(np.nanmin(eta)) - 0.2), top)
        ax.axhline(0.0, color="0.4", lw=0.8, ls=":")
    axes[0].set_ylabel(r"$\eta = y/d$ (0: top of the wall)")
    p = meta["parameters"]
    s_hat = next(iter(found_by_reading.values()))["scene"].s_hat
    d_hat = next(iter(found_by_reading.values()))["scene"].d_hat
    fig.suptitle(f"{name}: DEM {meta['verdict']} (profile window {meta['profile_window'][0]:g}-"
                 f"{meta['profile_window'][1]:g}); alpha = {p['alpha_deg']:g} deg, r = {p['r']:g}, "
                 f"mu = {p['mu']:g}, holdup {meta['holdup']:.4g}; model wall s_hat = {s_hat:.3g}, "
                 f"d_hat = {d_hat:g}", fontsize=10)
    if absent:
        axes[1].text(0.03, 0.97, "no converged model state:\n" + ", ".join(absent), transform=axes[1].transAxes,
                     va="top", ha="left", fontsize=9, bbox=dict(fc="white", ec="0.6", alpha=0.9))
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), fontsize=8.5, frameon=False)
    nrows = math.ceil(len(labels) / 4)
    fig.tight_layout(rect=(0, 0.04 + 0.035 * nrows, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)


_DEM_MARK = {"steady": ("o", "tab:green", "steady"), "transient": ("D", "gold", "transient (no verdict)"),
             "accelerating": ("^", "tab:red", "accelerating"), "stopped": ("s", "k", "stopped")}
_MODEL_MARK = {"flowing": ("o", "tab:green", "flowing state"), "near_packed": ("*", "tab:olive", "near-packed only"),
               "plug": ("X", "0.45", "plug only"),
               "nonphysical": ("P", "0.65", "nonphysical only"), "static": ("s", "0.8", "static column only"),
               "none": ("o", "none", "no steady state (census)")}


def _alpha_figure(alpha_range, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fams = list(alpha_range)
    fig, axes = plt.subplots(len(fams), 1, figsize=(9, 2.6 * len(fams) + 1.2), sharex=True)
    axes = np.atleast_1d(axes)
    rows = ["DEM"] + list(READINGS)
    for ax, fam in zip(axes, fams):
        d = alpha_range[fam]
        for a, v in d["dem"].items():
            mk, c, _ = _DEM_MARK[v]
            ax.plot(float(a), 0, marker=mk, color=c, ms=11, ls="none")
        for j, rd in enumerate(READINGS, start=1):
            for a, v in d["model"][rd].items():
                mk, c, _ = _MODEL_MARK[v["class"]]
                if v["class"] == "none":
                    ax.plot(float(a), j, marker="o", mfc="none", mec="0.3", ms=9, ls="none")
                else:
                    ax.plot(float(a), j, marker=mk, color=c, ms=11, ls="none")
                if v.get("all_starts_static_bed"):
                    ax.plot(float(a), j - 0.28, marker="v", color="saddlebrown", ms=5, ls="none")
        ax.set_yticks(range(len(rows)))
        ax.set_yticklabels(["DEM"] + [f"model, {r}" for r in READINGS])
        ax.set_ylim(len(rows) - 0.5, -0.6)
        ax.set_title(f"{fam}: {d['label']}", fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    axes[-1].set_xlabel(r"inclination $\alpha$ (deg)")
    h = [Line2D([], [], marker=m, color=c, ls="none", ms=9, label="DEM " + lab) for m, c, lab in _DEM_MARK.values()]
    h += [Line2D([], [], marker=m, color=c, ls="none", ms=9, label="model: " + lab)
          for k, (m, c, lab) in _MODEL_MARK.items() if k != "none"]
    h += [Line2D([], [], marker="o", mfc="none", mec="0.3", ls="none", ms=9, label="model: no steady state (census)"),
          Line2D([], [], marker="v", color="saddlebrown", ls="none", ms=6,
                 label="model: every start of the strategy ends as a static bed")]
    fig.legend(handles=h, loc="lower center", ncol=3, fontsize=8.5, frameon=False)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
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
        out += [f"**{fam}** ({d['label']}):", "",
                "| alpha (deg) | DEM | " + " | ".join(f"`{rd}`" for rd in doc["readings"]) + " |",
                "|---" * (2 + len(doc["readings"])) + "|"]
        alphas = sorted({float(a) for rd in doc["readings"] for a in d["model"][rd]})
        for a in alphas:
            k = f"{a:g}"
            cells = []
            for rd in doc["readings"]:
                v = d["model"][rd][k]
                cell = ", ".join(v["classes"]) if v["classes"] else "none"
                if v.get("all_starts_static_bed"):
                    cell += " (every start a static bed)"
                cells.append(cell)
            out.append(f"| {k} | {d['dem'].get(k, 'not run')} | " + " | ".join(cells) + " |")
        steady = d["dem_steady_alphas"]
        out += ["", f"DEM steady at alpha = {', '.join(f'{a:g}' for a in steady) or 'none'} deg; the model has a "
                "flowing state at " + "; ".join(
                    f"`{rd}`: {', '.join(f'{a:g}' for a in d['model_flowing_alphas'][rd]) or 'no alpha'}"
                    for rd in doc["readings"]) + " (of the alphas solved). Overlap of the DEM's steady alphas "
                "with the model's flowing ones: " + "; ".join(
                    f"`{rd}`: {', '.join(f'{a:g}' for a in sorted(set(steady) & set(d['model_flowing_alphas'][rd]))) or 'none'}"
                    for rd in doc["readings"]) + ".", ""]
    return out


def _findings(doc) -> list[str]:
    """Plain statements computed from the rows: agreement, disagreement, what cannot be compared."""
    out = []
    cases = doc["cases"]
    steady = [c for c, v in cases.items() if v["dem_verdict"] == "steady"]
    moving = [c for c, v in cases.items() if v["dem_verdict"] in ("accelerating", "transient")]
    stopped = [c for c, v in cases.items() if v["dem_verdict"] == "stopped"]
    # existence where DEM is steady
    for rd in doc["readings"]:
        fl = [c for c in steady if cases[c]["readings"][rd]["best_class"] == "flowing"]
        other = [f"{c} ({cases[c]['readings'][rd]['best_class']})" for c in steady
                 if cases[c]["readings"][rd]["best_class"] not in ("flowing", "none")]
        out.append(f"- **Existence, DEM steady ({len(steady)} runs), `{rd}`:** a flowing model state in "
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
             "(how they were made: `validation/dem/README.md`). Numbers: `validation/dem/data/comparison.csv` and "
             "`.json`; figures: `validation/dem/figures/compare_*.png`. Nothing is tuned: each model scene has the "
             "DEM case's parameters.", "",
             "How the cases are matched.", "",
             "- Amount of material: the holdup from the DEM particle count, N (pi d^3/6)/(Lx Ly d).",
             f"- Walls: rods (figures 9-10's scene): {w['rods']}. Flat plane (Walton, figure 6): {w['flat']}. "
             f"Random frozen base: {w['random']}. Here phi = {doc['random_base']['area_fraction']:.4g}: "
             f"s_hat = {doc['random_base']['s_hat_square']:.3g} (chosen), "
             f"{doc['random_base']['s_hat_hexagonal']:.3g} (hexagonal).",
             f"- Friction: {doc['model_friction']}.",
             f"- Heights: {doc['height_origin']} (holdup_below_eta0 = "
             f"{doc['holdup_below_eta0_range'][0]:.2g} to {doc['holdup_below_eta0_range'][1]:.2g}.)",
             "- States: " + doc["search"] + "; each state is classed flowing, plug, nonphysical or static (a frozen column).",
             "- Numbers measured on the model states with the DEM's definitions: "
             + "; ".join(f"{k}: {v}" for k, v in doc["definitions"].items() if k != "rel_") + ".",
             f"- In the tables a model number carries its relative difference (model - DEM)/|DEM|; "
             f"'agrees' means within {AGREE_RTOL:.0%}, twice the DEM's stiffness error in u (5 %; 10 % in k).",
             "", "### The cases", ""]
    lines += _case_table(doc)
    lines += ["", "### The alpha range of steady flow (bumpy base)", "",
              "DEM verdict per alpha against the states the model reaches per alpha "
              "(`figures/compare_alpha_range.png`).", ""]
    lines += _alpha_table(doc)
    sens = doc["s_hat_sensitivity"]
    if sens:
        lines += ["### The bumpy-base wall spacing", "",
                  f"The random base has no single s_hat; two other values than the chosen "
                  f"{doc['random_base']['s_hat_square']:.3g} (whose states are in the tables above):", "",
                  "| case | reading | s_hat | states |", "|---|---|---|---|"]
        keys = []
        for r in sens:
            k = (r["case"], r["reading"], r["s_hat"])
            if k not in keys:
                keys.append(k)
        for case, rd, sh in keys:
            rs = [r for r in sens if (r["case"], r["reading"], r["s_hat"]) == (case, rd, sh)]
            cell = ", ".join(f"{r['model_class']} (H {_g(r['model_H'])}, slip {_g(r['model_slip'])}, bulk nu "
                             f"{_g(r['model_bulk_nu'])})" if r["model_class"] != "none" else "no steady state (census)"
                             for r in rs)
            lines.append(f"| {case} | `{rd}` | {sh:.3g} | {cell} |")
        lines.append("")
    lines += ["### Where the model agrees, where it does not, what cannot be compared", ""]
    lines += _findings(doc)
    wal = doc["cases"].get("walton_fig6")
    if wal is not None:
        got = "; ".join(f"`{rd}`: {wal['readings'][rd]['best_class']}" for rd in doc["readings"])
        lines.append("- **Walton's case** is steady in DEM but crystallised (layers sliding over the flat wall, "
                     f"slip {_g(wal['dem']['slip'])}, mean u {_g(wal['dem']['mean_velocity'])}); its bulk nu and "
                     "slip describe that layered state, not the disordered flow the kinetic theory assumes, so a "
                     "model state there would not be a like-for-like comparison either; the model (wall s_hat = 0, "
                     f"d_hat = 10 as in the paper's figure 6) reaches: {got.replace('none', 'no steady state (census)')}.")
    lines += _stability_lines(doc)
    lines += [
              "- **Not compared:** rotational energy (the DEM's k is translational, as the model's), and any "
              "case beyond the committed runs (no second seed or larger box in DEM)."]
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
             "relative differences), `figures/compare_NAME.png` (the DEM profiles with +-2 s.e. bands and every "
             "model state: solid flowing, dashed plug or nonphysical) and `figures/compare_alpha_range.png`, "
             "and rewrites the section \"Against DEM\" at the end of `validation/REPORT.md` and this section. "
             "`--cache DIR` (outside the repository) keeps the solved cases; `tests/test_dem_compare.py` "
             "checks the committed files and re-solves one state. The wall mapping and the height origin are "
             "in `compare.py` (`WALL_MAPPING`, `ORIGIN`) and in the report.", "",
             "In short (numbers in `validation/REPORT.md`, \"Against DEM\"):", ""]
    lines += _findings(doc)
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
        cases[name] = {"dem_verdict": meta["verdict"], "wall": meta["parameters"]["wall"],
                       "model_wall": wall_parameters(meta), "dem": dem_numbers(meta),
                       "readings": {rd: {"best_class": _best_class(by_reading[rd]),
                                         "n_states": len(by_reading[rd]["states"]),
                                         "classes": [r.verdict for r, _ in by_reading[rd]["states"]],
                                         "strategy": by_reading[rd]["strategy"],
                                         "search_note": by_reading[rd]["search_note"],
                                         "energy_bound": by_reading[rd]["bound"]} for rd in readings}}
        if "_kn" not in name:
            _profile_figure(name, case, by_reading, outdir / "figures" / f"compare_{name}.png")

    # the alpha range of steady flow: DEM verdict per alpha against the model per alpha
    alpha_range = {}
    for fam, names in dem_data.SWEEPS.items():
        meta0 = dem_data.load_case(names[0])["meta"]
        p = meta0["parameters"]
        dem = {f"{dem_data.load_case(n)['meta']['parameters']['alpha_deg']:g}": dem_data.load_case(n)["meta"]["verdict"]
               for n in names}
        model = {}
        for rd in readings:
            model[rd] = {}
            for a in sorted(set(ALPHA_GRID) | {float(k) for k in dem}):
                f = get(model_scene(meta0, alpha_deg=a, reading=rd), rd)
                model[rd][f"{a:g}"] = {"class": _best_class(f), "classes": [r.verdict for r, _ in f["states"]],
                                       "strategy_status": f["strategy"]["status"],
                                       "all_starts_static_bed": f["strategy"].get("all_starts_static_bed", False)}
        steady = sorted(float(a) for a, v in dem.items() if v == "steady")
        alpha_range[fam] = {
            "label": f"bumpy base d_hat = 1, r = r_w = {p['r']:g}, mu = mu_w = {p['mu']:g}, holdup {meta0['holdup']:g}",
            "dem": dem, "dem_steady_alphas": steady,
            "model": model,
            "model_flowing_alphas": {rd: sorted(float(a) for a, v in model[rd].items() if v["class"] == "flowing")
                                     for rd in readings}}
    _alpha_figure(alpha_range, outdir / "figures" / "compare_alpha_range.png")

    # sensitivity of the bumpy-base mapping to s_hat
    sensitivity = []
    for name in SENSITIVITY_CASES:
        meta = dem_data.load_case(name)["meta"]
        for s in SENSITIVITY_S_HATS:
            for rd in readings:
                sc = model_scene(meta, s_hat=s, reading=rd)
                f = get(sc, rd)
                for r in case_rows(name, meta, rd, sc, f):
                    sensitivity.append({k: r[k] for k in ("case", "reading", "s_hat", "state", "model_class",
                                                          "model_slip", "model_surface_velocity", "model_bulk_nu",
                                                          "model_H", "strategy_status")})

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
        "s_hat_sensitivity": [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                               for k, v in r.items()} for r in sensitivity],
        "seconds": time.perf_counter() - t0,
    }
    (outdir / "data" / "comparison.json").write_text(json.dumps(doc, indent=1, default=_jsonable) + "\n")
    write_text(doc, report, readme)
    return doc


def _jsonable(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return str(v)


def _random_base() -> dict:
    phis = sorted({dem_data.load_case(n)["meta"]["base_area_fraction"] for n in dem_data.ALL_CASES
                   if dem_data.load_case(n)["meta"]["parameters"]["wall"] == "random"})
    if len(phis) != 1:
        raise ValueError(f"random bases with area fractions {phis}: expected one")
    return {"area_fraction": phis[0], "s_hat_square": s_hat_random(phis[0]),
            "s_hat_hexagonal": s_hat_random(phis[0], "hexagonal")}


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
