"""One picture per figure of the paper, in its layout: panels (a)-(c) as captioned, one row per reading.

Profiles are drawn against eta = y/d (vertical, as in the paper) up to 1.1 x the largest
H(1e-2) of the flowing states in the row.  Each flowing state has its own colour (a curve
with several states is labelled [1], [2], ...); plugs are dashed and nonphysical states
dotted, both grey and labelled with their class.  A row with no converged state says so.  The horizontal tick
on each flowing curve marks H(1e-2).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..io import runlog
from .cases import FIELD_LABELS, curve_label

STYLES = {"flowing": dict(lw=1.6), "plug": dict(color="0.5", ls="--", lw=1.1),
          "nonphysical": dict(color="0.5", ls=":", lw=1.3)}


def _top(states):
    Hs = [s.H["0.01"] for s in states if s.flowing and math.isfinite(s.H["0.01"])]
    if not Hs:
        Hs = [s.H["0.01"] for s in states if math.isfinite(s.H["0.01"])]
    return 1.1 * max(Hs) if Hs else None


def plot_figure(spec, results: dict, path: Path) -> Path:
    """``results``: reading -> [(scene name, CaseResult)] in curve order.  Writes ``path`` (PNG)."""
    readings = list(results)
    ncol = len(spec.panels)
    fig = Figure(figsize=(3.6 * ncol + 1.2, 3.3 * len(readings) + 0.6))
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(fig.subplots(len(readings), ncol, squeeze=False))
    for i, rd in enumerate(readings):
        curves = results[rd]
        states = [s for _, c in curves for s in c.states]
        top = _top(states)
        for j, f in enumerate(spec.panels):
            ax = axes[i, j]
            k = 0                                   # one colour per flowing state, in curve order
            for name, case in curves:
                many = len(case.states) > 1
                for n, s in enumerate(case.states):
                    colour = f"C{k % 10}"
                    k += s.flowing
                    eta = np.asarray(s.profile["eta"])
                    y = np.asarray(s.profile[f])
                    keep = eta <= top if top else slice(None)
                    st = dict(STYLES[s.verdict])
                    if s.flowing:
                        st["color"] = colour
                    lab = curve_label(spec, name) + (f" [{n + 1}]" if many else "")
                    if not s.flowing:
                        lab += f" ({s.verdict})"
                    ax.plot(y[keep], eta[keep], label=lab, **st)
                    if s.flowing and math.isfinite(s.H["0.01"]):
                        ax.plot([np.interp(s.H["0.01"], eta, y)], [s.H["0.01"]], marker="_", ms=9, color=colour)
            if not states:
                ax.text(0.5, 0.5, "no converged state", transform=ax.transAxes, ha="center", va="center",
                        color="0.4")
                ax.set_xticks([])
                ax.set_yticks([])
            elif j == 0:
                missing = [curve_label(spec, name) for name, case in curves if not case.states]
                if missing:
                    ax.text(0.97, 0.97, "no converged state:\n" + "\n".join(missing), transform=ax.transAxes,
                            ha="right", va="top", fontsize=7, color="0.4")
            ax.grid(alpha=0.3)
            if i == len(readings) - 1:
                ax.set_xlabel(f"({'abc'[j]}) {FIELD_LABELS[f]}")
            if j == 0:
                ax.set_ylabel(f"{rd}\n" + r"$\eta = y/d$")
        handles, labels = axes[i, 0].get_legend_handles_labels()
        if handles:
            axes[i, ncol - 1].legend(handles, labels, fontsize=7, loc="best")
    fig.suptitle(f"Figure {spec.number}: {spec.caption}", fontsize=9, wrap=True)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return runlog.save_figure(fig, path, dpi=100)


def plot_existence(scan: dict, path: Path) -> Path:
    """The alpha window of steady flow for figure 3's walls: bound and solver, one panel per (reading, wall).

    ``scan``: see :func:`bvp_chute.reproduce.existence.scan_existence`.
    """
    readings = list(scan["readings"])
    walls = scan["walls"]
    fig = Figure(figsize=(4.0 * len(walls), 2.9 * len(readings) + 0.7))
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(fig.subplots(len(readings), len(walls), squeeze=False, sharex=True))
    colours = {"no_flow_dissipative": "#f4b6b6", "no_flow_productive": "#f2c98a", "wall_sink": "#dfe8f5",
               "none": "white", "min_holdup": "#e5f3e0"}
    m_scan = scan["holdup"]
    for i, rd in enumerate(readings):
        for j, wall in enumerate(walls):
            ax = axes[i, j]
            b = scan["bounds"][rd][wall]
            a = np.asarray(b["alpha"])
            da = a[1] - a[0]
            for ak, case in zip(a, b["case"]):
                ax.axvspan(ak - da / 2, ak + da / 2, color=colours[case], lw=0)
            mm = np.asarray(b["min_holdup"], dtype=float)
            ax.semilogy(a, np.where(np.isfinite(mm), mm, np.nan), "-", color="C2", lw=1.2,
                        label="bound: m_min (flow needs holdup above)")
            ax.axhline(m_scan, color="0.3", lw=0.8, ls="--", label=f"scan holdup {m_scan:g}")
            sv = scan["solver"][rd][wall]
            for ak, cls in zip(sv["alpha"], sv["verdict"]):
                mk = {"flowing": ("o", "C0"), "plug": ("s", "0.5"), "nonphysical": ("^", "0.5"),
                      "nothing": ("x", "k")}[cls]
                ax.plot([ak], [m_scan], marker=mk[0], color=mk[1], ms=5, ls="none")
            ax.set_ylim(1e-4, 1e3)
            ax.set_xlim(a[0] - da / 2, a[-1] + da / 2)
            ax.grid(alpha=0.3, which="both", lw=0.3)
            if i == 0:
                ax.set_title(f"s_hat = {wall:g}", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{rd}\nholdup m / d")
            if i == len(readings) - 1:
                ax.set_xlabel("alpha (deg)")
    from matplotlib.patches import Patch
    from matplotlib.lines import Line2D
    handles = [Patch(color=colours["no_flow_dissipative"], label="no flow: bulk and wall dissipate"),
               Patch(color=colours["no_flow_productive"], label="no flow: bulk and wall produce"),
               Patch(color=colours["min_holdup"], label="flow needs holdup >= m_min"),
               Patch(facecolor="white", edgecolor="0.6", label="no bound (P/eps crosses 1)"),
               Patch(color=colours["wall_sink"], label="needs an absorbing wall state"),
               Line2D([], [], color="C2", label="m_min"),
               Line2D([], [], marker="o", color="C0", ls="none", label="solver: flowing"),
               Line2D([], [], marker="s", color="0.5", ls="none", label="solver: plug/nonphysical"),
               Line2D([], [], marker="x", color="k", ls="none", label="solver: nothing converged")]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=7, frameon=False)
    fig.suptitle("Where steady flow can exist: figure 3's walls (mu = 0.41, r = 0.84, d_hat = 1), "
                 f"energy bound and solver (multiplicity search at holdup {m_scan:g})", fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return runlog.save_figure(fig, path, dpi=100)


__all__ = ["plot_existence", "plot_figure"]
