"""``census.png`` drawn: the solution set of a scene from :func:`bvp_chute.io.census.picture_data`.

Two panels, the slip velocity and H(1e-2) of every steady state against the holdup, one style per
class (flowing, near_packed, plug, nonphysical, static), folds and the asymptotes where a branch runs
to w_top -> 0 or infinity marked, the requested holdup (or height) drawn with the states found there.
The data is plain (numbers, strings, arrays), so the drawing can run in another process
(:mod:`bvp_chute.io.painter`); this module is the one of ``chute census``'s that imports matplotlib.
"""
from __future__ import annotations

import math
import textwrap

import numpy as np
from matplotlib.ticker import FuncFormatter, NullLocator

from .style import GREY, new_figure as _figure, style_axes as _style

#: how each class is drawn: colour, marker
CLASS_STYLE = {"flowing": ("C0", "o"), "near_packed": ("C2", "P"), "plug": ("C1", "s"), "nonphysical": ("C3", "x"),
               "static": (GREY, "v")}


def _plain(v, _pos=None) -> str:
    return f"{v:g}"


def _plain_2_5(v, _pos=None) -> str:
    """A minor tick's label on a log axis: only at 2 and 5 times a power of ten."""
    if not v > 0:
        return ""
    lead = v / 10.0 ** math.floor(math.log10(v) + 1e-9)
    return f"{v:g}" if any(abs(lead - k) < 1e-6 for k in (2.0, 5.0)) else ""


def draw(data: dict):
    """The figure of ``data`` (:func:`bvp_chute.io.census.picture_data`)."""
    fig = _figure(figsize=(11.0, 4.6))
    axes = fig.subplots(1, 2)
    cu = data["curve"]
    target = data["target"]
    folds = data["folds"]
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
        for k, f in enumerate(folds):
            ax.axvline(f, color="C2", ls=":", lw=1.0, zorder=0, label="fold" if (ax is axes[0] and k == 0) else None)
        first = True
        for _side, asymptotes in data["ends"]:
            for a in asymptotes:
                ax.axvline(a, color="C4", ls="--", lw=0.8, zorder=0,
                           label="asymptote (w_top → 0 or ∞)" if (ax is axes[0] and first) else None)
                first = False
        if target is not None:
            if target["height"] is None and len(target["holdups"]) == 1:
                ax.axvline(target["holdups"][0], color="k", lw=0.9, zorder=0)
            if target["height"] is not None and key == "height":
                ax.axhline(target["height"], color="k", lw=0.9, zorder=0)
            for i, st in enumerate(target["states"]):
                v = st[key]
                if math.isfinite(v):
                    ax.scatter([st["holdup"]], [v], s=70, facecolor="none", edgecolor="k", lw=1.2, zorder=3,
                               label="at the requested " + ("holdup" if target["height"] is None else "height")
                               if (ax is axes[0] and i == 0) else None)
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
        if not len(cu.get("holdup", ())) and math.isfinite(data["holdups"][0]):
            ax.set_xlim(data["holdups"][0], data["holdups"][-1])     # the range asked for, empty
    lo, hi = data["holdups"][0], data["holdups"][-1]
    if not len(cu.get("holdup", ())):
        # nothing to draw: say why in the picture (the census's certificate, wrapped)
        axes[0].text(0.5, 0.5, "no zero curve in the range:\n" + "\n".join(textwrap.wrap(data["certificate"], 60)),
                     transform=axes[0].transAxes, ha="center", va="center", fontsize=8, color="0.3")
    what = ""
    if target is not None:
        where = (f"holdup {target['holdups'][0]:g}" if target["height"] is None
                 else f"H({target['surface_nu']:g}) = {target['height']:g}")
        nflow = sum(st["flowing"] for st in target["states"])
        what = f"; at {where}: {len(target['states'])} state(s), {nflow} flowing"
    wall = "" if data["wall"] == "bumpy" else f", {data['wall']} wall"
    fig.suptitle(f"{data['scene']} ({data['reading']}{wall}): every steady state for holdups {lo:g}-{hi:g}{what}",
                 fontsize=10)
    if len(cu.get("holdup", ())) or (target is not None and target["states"]):
        axes[0].legend(fontsize=7, loc="best")
    # the numbers of the marked lines, in a line under the panels (not over the data)
    notes = [f"folds at holdup {', '.join(f'{f:.8g}' for f in folds)}"] if folds else ["no fold in the range"]
    for side, asymptotes in data["ends"]:
        if asymptotes:
            notes.append(f"a branch runs to w_top -> {'infinity' if side == 'hot' else '0'} at holdup "
                         + ", ".join(f"{a:.4g}" for a in asymptotes))
    fig.text(0.01, 0.01, "; ".join(notes), fontsize=8, color="0.3")
    # fixed margins (what tight_layout chose for figure 9's picture, with room to spare for wider tick
    # labels): tight_layout measured every text of the figure, about 0.3 s of a census command
    fig.subplots_adjust(left=0.075, right=0.985, bottom=0.17, top=0.855, wspace=0.16)
    return fig


def warm_up():
    """Draw a small picture of the same kind into memory: matplotlib's first drawing (fonts, text
    layout, the log axes) costs what a second one does not; a painter does it while it waits."""
    import io
    curve = {"curve": np.zeros(3), "holdup": np.array([0.5, 1.0, 2.0]), "class": np.array(["flowing"] * 3),
             "slip_velocity": np.array([1.0, 10.0, 1000.0]), "height": np.array([5.0, 10.0, 20.0])}
    data = {"curve": curve, "folds": [1.5], "ends": [("hot", [0.4])], "holdups": [0.1, 20.0], "certificate": "",
            "scene": "warm-up", "reading": "derived", "wall": "bumpy", "target": None}
    draw(data).savefig(io.BytesIO(), format="png", dpi=130)


__all__ = ["CLASS_STYLE", "draw", "warm_up"]
