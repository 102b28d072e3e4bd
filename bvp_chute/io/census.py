"""What ``chute census`` writes: states.csv (every zero-curve point), summary.json, census.png.

The picture is the solution set of the scene: the slip velocity and H(1e-2) of every steady state
against the holdup, one style per class (flowing, plug, nonphysical, static), folds marked, the
asymptotes where a branch runs to w_top -> 0 or infinity marked, and the requested holdup (or
height) drawn with the states found there.
"""
from __future__ import annotations

import csv
import math
import textwrap
from pathlib import Path

import numpy as np
from matplotlib.ticker import FuncFormatter, NullLocator

from ..solve.census import CURVE_COLUMNS
from . import runlog
from .plots import GREY, new_figure as _figure, style_axes as _style

#: how each class is drawn: colour, marker
CLASS_STYLE = {"flowing": ("C0", "o"), "near_packed": ("C2", "P"), "plug": ("C1", "s"), "nonphysical": ("C3", "x"), "static": (GREY, "v")}
STATE_COLUMNS = CURVE_COLUMNS + ("reading",)


def _f(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


def write_states_csv(curve: dict, reading: str, path: Path) -> Path:
    """One row per zero-curve point: ``STATE_COLUMNS`` (the curve's number, the point's holdup, w_top,
    numbers, class, regime and the reading)."""
    n = len(curve.get("holdup", ()))
    with runlog.creating(path) as p, open(p, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(STATE_COLUMNS)
        for i in range(n):
            row = []
            for k in CURVE_COLUMNS:
                v = curve[k][i]
                row.append(v if isinstance(v, str) else (f"{float(v):.12g}" if np.isfinite(v) else ""))
            w.writerow(row + [reading])
    return path


def census_record(target, curve_census=None) -> dict:
    """The JSON document of a census: the states at the requested holdup or height (``states``), the
    folds and the ends of ``curve_census`` (the range drawn), the certificates."""
    c = target
    out = {"scene": c.scene.name, "reading": c.scene.model.label,
           "holdup": list(c.holdups) if len(c.holdups) > 1 else c.holdups[0],
           "height": c.height, "surface_nu": c.surface_nu if c.height is not None else None,
           "states": [st.summary() for st in c.states],
           "n_states": len(c.states), "n_flowing": sum(st.flowing for st in c.states),
           "certificate": c.certificate, "w_range": list(c.w_range), "trajectories": c.trajectories,
           "ends": [{"side": e.side, "w_top": e.w, "certified": e.certified, "asymptotes": list(e.asymptotes),
                     "note": e.note} for e in c.ends]}
    rng = curve_census if curve_census is not None else (c if c.curve else None)
    if rng is not None:
        out["range"] = {"holdups": list(rng.holdups), "points": int(len(rng.curve.get("holdup", ()))),
                        "certificate": rng.certificate,
                        "asymptotes": {e.side: list(e.asymptotes) for e in rng.ends}}
        out["folds"] = [{"holdup": f.holdup, "w_top": f.w_top, "accuracy": _f(f.accuracy), "kind": f.kind}
                        for f in rng.folds]
    else:
        out["folds"] = []
    return out


def _plain(v, _pos=None) -> str:
    return f"{v:g}"


def _plain_2_5(v, _pos=None) -> str:
    """A minor tick's label on a log axis: only at 2 and 5 times a power of ten."""
    if not v > 0:
        return ""
    lead = v / 10.0 ** math.floor(math.log10(v) + 1e-9)
    return f"{v:g}" if any(abs(lead - k) < 1e-6 for k in (2.0, 5.0)) else ""


def census_figure(curve_census, target=None):
    """The solution set (module docstring): two panels, slip velocity and H(1e-2) against the holdup."""
    fig = _figure(figsize=(11.0, 4.6))
    axes = fig.subplots(1, 2)
    cu = curve_census.curve
    # plain-text labels, not mathtext as the other pictures: a census command draws one picture, and
    # building the mathtext parser for it, with the log axis's minor ticks, was 0.12 s of the command's
    # 0.27 s of drawing (figure 9's scene)
    keys = (("slip_velocity", "slip velocity u_w/√(gd)"), ("height", "H(10⁻²)/d"))
    for ax, (key, label) in zip(axes, keys):
        _style(ax)
        if len(cu.get("holdup", ())):
            # every zero curve in one line, NaN between curves (one artist, not one per curve)
            xs, ys = [], []
            for c in sorted(set(cu["curve"])):
                m = cu["curve"] == c
                x, y = cu["holdup"][m], cu[key][m]
                ok = np.isfinite(x) & np.isfinite(y)
                xs += [x[ok], [np.nan]]
                ys += [y[ok], [np.nan]]
            ax.plot(np.concatenate(xs), np.concatenate(ys), "-", color="0.75", lw=0.8, zorder=1)
            for cls, (col, mk) in CLASS_STYLE.items():
                m = (cu["class"] == cls) & np.isfinite(cu[key])
                if m.any():
                    ax.scatter(cu["holdup"][m], cu[key][m], s=10 if mk != "x" else 14, color=col, marker=mk,
                               label=f"{cls} ({int(m.sum())} points)" if ax is axes[0] else None, zorder=2,
                               linewidths=0.8)
        for k, f in enumerate(curve_census.folds):
            ax.axvline(f.holdup, color="C2", ls=":", lw=1.0, zorder=0,
                       label="fold" if (ax is axes[0] and k == 0) else None)
        first = True
        for e in curve_census.ends:
            for a in e.asymptotes:
                ax.axvline(a, color="C4", ls="--", lw=0.8, zorder=0,
                           label="asymptote (w_top → 0 or ∞)" if (ax is axes[0] and first) else None)
                first = False
        if target is not None:
            if target.height is None and len(target.holdups) == 1:
                ax.axvline(target.holdups[0], color="k", lw=0.9, zorder=0)
            if target.height is not None and key == "height":
                ax.axhline(target.height, color="k", lw=0.9, zorder=0)
            for st in target.states:
                v = st.slip_velocity if key == "slip_velocity" else st.height[1e-2]
                col, mk = CLASS_STYLE[st.verdict]
                if math.isfinite(v):
                    ax.scatter([st.holdup], [v], s=70, facecolor="none", edgecolor="k", lw=1.2, zorder=3,
                               label="at the requested " + ("holdup" if target.height is None else "height")
                               if (ax is axes[0] and st is target.states[0]) else None)
        ax.set_xscale("log")
        vals = cu[key][np.isfinite(cu[key])] if len(cu.get("holdup", ())) else np.array([])
        logs = [ax.xaxis]
        if vals.size and np.all(vals > 0) and vals.max() / vals.min() > 100:
            ax.set_yscale("log")
            logs.append(ax.yaxis)
        # plain numbers on log axes (0.1, 1, 10, and 2 and 5 between on the holdup axis): a holdup
        # reads better so than as 10^-1, and plain labels need no mathtext (a third of the picture's cost)
        for axis in logs:
            axis.set_major_formatter(FuncFormatter(_plain))
            if axis is ax.xaxis:
                axis.set_minor_formatter(FuncFormatter(_plain_2_5))
            else:       # the decades alone on a log-scaled value axis: its minor ticks would carry no label
                axis.set_minor_locator(NullLocator())
        ax.tick_params(which="minor", labelsize=8)
        ax.set_xlabel("holdup m = ∫ν dη (in d)", fontsize=9)
        ax.set_ylabel(label, fontsize=9)
        if not len(cu.get("holdup", ())) and math.isfinite(curve_census.holdups[0]):
            ax.set_xlim(curve_census.holdups[0], curve_census.holdups[-1])     # the range asked for, empty
    sc = curve_census.scene
    lo, hi = curve_census.holdups[0], curve_census.holdups[-1]
    if not len(cu.get("holdup", ())):
        # nothing to draw: say why in the picture (the census's certificate, wrapped)
        axes[0].text(0.5, 0.5, "no zero curve in the range:\n" + "\n".join(textwrap.wrap(curve_census.certificate, 60)),
                     transform=axes[0].transAxes, ha="center", va="center", fontsize=8, color="0.3")
    what = ""
    if target is not None:
        where = (f"holdup {target.holdups[0]:g}" if target.height is None
                 else f"H({target.surface_nu:g}) = {target.height:g}")
        nflow = sum(st.flowing for st in target.states)
        what = f"; at {where}: {len(target.states)} state(s), {nflow} flowing"
    wall = "" if sc.wall == "bumpy" else f", {sc.wall} wall"
    fig.suptitle(f"{sc.name} ({sc.model.label}{wall}): every steady state for holdups {lo:g}-{hi:g}{what}",
                 fontsize=10)
    if len(cu.get("holdup", ())) or (target is not None and target.states):
        axes[0].legend(fontsize=7, loc="best")
    # the numbers of the marked lines, in a line under the panels (not over the data)
    notes = [f"folds at holdup {', '.join(f'{f.holdup:.8g}' for f in curve_census.folds)}"] if curve_census.folds \
        else ["no fold in the range"]
    for e in curve_census.ends:
        if e.asymptotes:
            notes.append(f"a branch runs to w_top -> {'infinity' if e.side == 'hot' else '0'} at holdup "
                         + ", ".join(f"{a:.4g}" for a in e.asymptotes))
    fig.text(0.01, 0.01, "; ".join(notes), fontsize=8, color="0.3")
    # fixed margins (what tight_layout chose for figure 9's picture, with room to spare for wider tick
    # labels): tight_layout measured every text of the figure, about 0.3 s of a census command
    fig.subplots_adjust(left=0.075, right=0.985, bottom=0.17, top=0.855, wspace=0.16)
    return fig


__all__ = ["CLASS_STYLE", "STATE_COLUMNS", "census_figure", "census_record", "write_states_csv"]
