"""Pictures: profiles (one state or several overlaid), branches, the cross-check.

Drawn with matplotlib's object interface (``matplotlib.figure.Figure`` on an Agg canvas), so
that nothing here changes matplotlib's global backend or state.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def _figure(**kw) -> Figure:
    fig = Figure(**kw)
    FigureCanvasAgg(fig)
    return fig


def _title(sol) -> str:
    sc = sol.scene
    amount = f"holdup {sc.holdup:.4g}" if sc.holdup is not None else f"H({sc.surface_nu:g}) = {sc.height:g}"
    return (f"{sc.name} [{sc.model.label}; {sol.verdict}]: alpha = {sc.alpha_deg:g} deg, r = {sc.r:g}, "
            f"r_w = {sc.r_w:g}, mu = {sc.mu:g}, mu_w = {sc.mu_w:g}, s_hat = {sc.s_hat:g}, d_hat = {sc.d_hat:g}, "
            f"{amount}")


#: an overlay of more states than this gets a colour scale instead of a legend
MAX_LEGEND = 10


def _cmap(x):
    from matplotlib import colormaps
    return colormaps["viridis"](x)


def plot_profiles(sols, path: Path, labels=None, eta_max=None, title=None) -> Path:
    """u, nu and w against eta = y/d, as in the paper's figures (a), (b), (c).

    ``sols`` may hold several solutions (a sweep): they are overlaid, one label each.
    Flowing states are solid lines; converged plugs and nonphysical states are dashed grey
    lines labelled with their class; failed solves are left out (with their labels).
    """
    labels = list(labels) if labels is not None else [s.scene.name for s in sols]
    pairs = [(s, lab) for s, lab in zip(sols, labels) if s.status == "converged"]
    fig = _figure(figsize=(11, 4.2))
    axes = fig.subplots(1, 3, sharey=True)
    many = len(pairs) > MAX_LEGEND
    colours = _cmap(np.linspace(0.05, 0.95, len(pairs))) if many else [None] * len(pairs)
    for (s, lab), col in zip(pairs, colours):
        H = s.state.height[1e-3]
        top = eta_max or (H * 1.15 if np.isfinite(H) else s.eta[-1])      # H(1e-3) x 1.15: the saltation layer shows
        keep = s.eta <= top
        style = ({} if col is None else dict(color=col, lw=0.8)) if s.success else dict(color="0.55", ls="--")
        if not s.success:
            lab = f"{lab} ({s.verdict})"
        for ax, f in zip(axes, ("u", "nu", "w")):
            ax.plot(getattr(s, f)[keep], s.eta[keep], label=lab, **style)
    for ax, t in zip(axes, (r"(a) $\hat u$", r"(b) $\nu$", r"(c) $w = \hat k^{1/2}$")):
        ax.set_xlabel(t)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"$\eta = y/d$")
    if many:                    # a colour scale instead of a legend of dozens of entries
        axes[0].text(0.03, 0.97, f"{len(pairs)} states, colour from\n{pairs[0][1]} (dark)\nto {pairs[-1][1]} (light)",
                     transform=axes[0].transAxes, ha="left", va="top", fontsize=7)
    else:
        axes[0].legend(fontsize=8)
    fig.suptitle(title if title is not None else (_title(pairs[0][0]) if len(pairs) == 1 else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)


def plot_branch(branch, path: Path, title="") -> Path:
    """Bifurcation diagram: flow rate and max nu against the parameter, folds marked, non-flows grey."""
    v = np.array([p.value for p in branch.points])
    flowing = np.array([p.solution.success for p in branch.points])
    fig = _figure(figsize=(10, 4))
    axes = fig.subplots(1, 2)
    for ax, f, lab in zip(axes, ("flow_rate", "max_nu"), (r"flow rate $\int \nu u\, d\eta$", r"max $\nu$")):
        y = np.array([getattr(p.solution.state, f) for p in branch.points])
        ax.plot(v, y, "-", color="0.75", lw=1)
        ax.plot(v[flowing], y[flowing], ".", color="C0", label="flowing")
        if np.any(~flowing):
            ax.plot(v[~flowing], y[~flowing], "x", color="0.45", ms=4, label="plug or nonphysical")
            ax.legend(fontsize=8)
        for fo in branch.folds:
            ax.axvline(fo["value"], color="r", ls=":", lw=1)
            ax.plot([fo["value"]], [fo[f]], "rx")
        ax.set_xlabel(branch.param)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    if title:
        folds = ", ".join(f"{fo['value']:.4g}" for fo in branch.folds)
        fig.suptitle(f"{title}: branch in {branch.param}" + (f", folds at {folds}" if folds else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)


def plot_crosscheck(paper, sol, path, title="") -> Path:
    """u, nu, w against eta: collocation (line) and the §5 scheme (markers)."""
    H4 = sol.height[1e-4]
    top = min(H4 if np.isfinite(H4) else sol.eta[-1], sol.eta[-1]) * 1.1
    fig = _figure(figsize=(11, 4))
    axs = fig.subplots(1, 3, sharey=True)
    sel = paper.eta <= top
    for ax, k, lab in zip(axs, ("u", "nu", "w"), ("u/(dg)^1/2", "nu", "w = (k/dg)^1/2")):
        m = sol.eta <= top
        ax.plot(getattr(sol, k)[m], sol.eta[m], "-", label="collocation")
        ax.plot(getattr(paper, k)[sel], paper.eta[sel], ".", ms=3, label=f"§5 scheme (n = {paper.options.n})")
        ax.set_xlabel(lab)
    axs[0].set_ylabel("eta = y/d")
    axs[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return Path(path)
