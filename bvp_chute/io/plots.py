"""Pictures: profiles (one state or several overlaid), branches, the cross-check.

Drawn with matplotlib's object interface (``matplotlib.figure.Figure`` on an Agg canvas), so
that nothing here changes matplotlib's global backend or state.

One style for every picture: mathtext labels with the scalings of (26) (the ``Solution``
docstring: u and w in (gd)^1/2, w = k^1/2, heights in d), eta = y/d on the vertical axis as in
the paper, a light grid, and a title naming the scene, the reading, the state and its class.
Flowing states are drawn in colour, converged states that are not flows (plugs, nonphysical
states) dashed grey, and values that gave no flowing state are listed in a note, never
dropped silently.

Every drawing function takes live results (``Solution``, ``Branch``) or what
:mod:`bvp_chute.io.saved` reads back from a folder (``Profile``, ``BranchData``).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..model.scene import AMOUNT, HEIGHT_ONLY, number_fields
from . import runlog
from .style import DPI, GREY, new_figure, style_axes
from .saved import BRANCH_COLUMNS, BranchData, Profile, branch_data, from_solution, value_texts

#: an overlay of more states than this gets a colour scale instead of a legend
MAX_LEGEND = 10
#: axis labels of the three profile panels, with their scalings (eta = y/d, u and w in (gd)^1/2)
FIELD_LABELS = {"u": r"$u/(gd)^{1/2}$", "nu": r"$\nu$", "w": r"$w = k^{1/2}/(gd)^{1/2}$"}
PANEL_TITLES = {"u": "(a) velocity", "nu": "(b) volume fraction", "w": "(c) fluctuation velocity"}
ETA_LABEL = r"$\eta = y/d$"
#: the scene parameters as printed: mathtext symbol and unit
PARAM_SYMBOLS = {"alpha_deg": (r"\alpha", "°"), "holdup": ("m", ""), "height": ("H", ""), "r": ("r", ""),
                 "r_w": ("r_w", ""), "mu": (r"\mu", ""), "mu_w": (r"\mu_w", ""), "s_hat": (r"\hat{s}", ""),
                 "d_hat": (r"\hat{d}", ""), "surface_nu": (r"\nu_s", "")}
PARAM_AXIS = {"alpha_deg": r"$\alpha$ (deg)", "holdup": r"holdup $m$ (in $d$)", "height": r"height $H/d$",
              "r": r"$r$", "r_w": r"$r_w$", "mu": r"$\mu$", "mu_w": r"$\mu_w$", "s_hat": r"$\hat{s}$",
              "d_hat": r"$\hat{d}$"}
#: axis labels of the quantities a branch can be drawn in (``saved.BRANCH_COLUMNS``)
_BRANCH_LABELS = {
    "flow_rate": r"flow rate $\int\nu u\,d\eta\ /\ d\,(gd)^{1/2}$",
    "slip_velocity": r"slip velocity $u_w/(gd)^{1/2}$",
    "surface_velocity": r"surface velocity $u_\mathrm{top}/(gd)^{1/2}$",
    "max_nu": r"$\nu_\mathrm{max}$",
    "wall_nu": r"$\nu_w$ (at the wall)",
    "wall_w": r"$w_w/(gd)^{1/2}$ (at the wall)",
    "mean_nu": r"$\bar\nu$ over $[0, H(10^{-2})]$",
    "height": r"$H(10^{-2})/d$",
}
#: name -> (column of branch.csv, axis label)
BRANCH_Y = {k: (c, _BRANCH_LABELS[k]) for k, c in BRANCH_COLUMNS.items()}

_figure = new_figure


def _save(fig: Figure, path) -> Path:
    return runlog.save_figure(fig, path, dpi=DPI)


_style = style_axes


def param_label(param: str, value: float, text: str | None = None) -> str:
    """A legend entry such as ``α = 20.7°`` (mathtext); ``text`` is the value as written (default ``%g``)."""
    sym, unit = PARAM_SYMBOLS.get(param, (param.replace("_", r"\_"), ""))
    return f"${sym}$ = {text if text is not None else f'{value:g}'}{unit}"


def param_axis(param: str) -> str:
    return PARAM_AXIS.get(param, param)


def _scene_line(params: dict) -> str:
    parts = [param_label(k, params[k]) for k in number_fields()
             if k not in AMOUNT + HEIGHT_ONLY and params.get(k) is not None]
    if params.get("holdup") is not None:
        parts.append(param_label("holdup", params["holdup"]))
    elif params.get("height") is not None:
        parts.append(f"$H({params.get('surface_nu') or 1e-2:g})$ = {params['height']:g}")
    return ", ".join(parts)


def _as_profile(x, label="", state=None) -> Profile:
    return x if isinstance(x, Profile) else from_solution(x, label=label, state=state)


def state_words(p: Profile) -> str:
    """'state 2: dense, flowing' / 'dilute, plug (not a flow)' / 'no converged state (status)'."""
    head = f"state {p.state}: " if p.state is not None else ""
    if not p.converged:
        return head + f"no converged state ({p.status})"
    cls = p.verdict if p.success else f"{p.verdict} (not a flow)"
    return head + (f"{p.regime} state, {cls}" if p.regime else cls)


def numbers_line(p: Profile) -> str:
    """H(1e-2), mean nu over [0, H], slip and flow rate of one state, for its title."""
    h, m = p.height.get(1e-2, math.nan), p.mean_nu.get(1e-2, math.nan)
    parts = [rf"$H(10^{{-2}}) = {h:.4g}$" if math.isfinite(h) else r"$H(10^{-2})$: not in the domain",
             rf"$\bar\nu = {m:.3g}$ over $[0, H]$" if math.isfinite(m) else r"$\bar\nu$: n/a",
             rf"slip $u_w = {p.slip_velocity:.4g}$", rf"flow rate $\int\nu u\,d\eta = {p.flow_rate:.4g}$"]
    return ",  ".join(parts)


def _top(profs, eta_max=None) -> float:
    if eta_max:
        return eta_max
    tops = []
    for p in profs:
        H = p.height.get(1e-3, math.nan)
        tops.append(min(H * 1.15, p.eta[-1]) if math.isfinite(H) else p.eta[-1])   # the saltation layer shows
    return max(tops)


def profiles_figure(items, labels=None, eta_max=None, title=None, values=None, param=None, notes=(),
                    states=None) -> Figure:
    """u, nu and w against eta = y/d, as in the paper's figures (a), (b), (c).

    ``items`` are Solutions or saved Profiles.  One state: drawn with H(1e-2) marked on each
    panel and its H, mean nu, slip and flow rate in a box.  Several (a sweep, ``--all``,
    ``chute plot DIR DIR``): overlaid with ``labels``; more than ``MAX_LEGEND`` get a colour
    scale (by ``values`` of ``param`` when given) instead of a legend.  Converged states that
    are not flows are dashed grey; items with no converged state are listed in a note below
    the panels, with ``notes``.
    """
    items = list(items)
    labels = list(labels) if labels is not None else [None] * len(items)
    states = list(states) if states is not None else [None] * len(items)
    profs = []
    for x, lab, st in zip(items, labels, states):
        p = _as_profile(x, state=st)
        if lab is not None:
            p.label = lab
        elif not p.label:
            p.label = p.name
        profs.append(p)
    drawn_idx = [i for i, p in enumerate(profs) if p.converged]
    drawn = [profs[i] for i in drawn_idx]
    missing = [p for p in profs if not p.converged]
    notes = list(notes)
    if missing:
        notes.append("no converged state: " + ", ".join(f"{p.label} ({p.status or 'failed'})" for p in missing))
    rejected = [p for p in drawn if not p.success]
    if rejected and len(drawn) > 1:
        notes.append("converged but not a flow (dashed grey): "
                     + ", ".join(p.label if p.verdict in p.label else f"{p.label} ({p.verdict})" for p in rejected))
    single = len(profs) == 1 and len(drawn) == 1
    many = len(drawn) > MAX_LEGEND
    n_rows = 0 if (single or len(drawn) > MAX_LEGEND) else -(-len(drawn) // 3)
    fig = _figure(figsize=(11, (4.9 if single else 4.6) + 0.25 * len(notes) + 0.2 * n_rows))
    axes = fig.subplots(1, 3, sharey=True)
    if not drawn:
        for ax in axes:
            ax.text(0.5, 0.5, "nothing converged", transform=ax.transAxes, ha="center", color=GREY)
    cmap = norm = None
    if many:
        from matplotlib import colormaps
        from matplotlib.colors import Normalize
        cmap = colormaps["viridis"]
        vals = [values[i] for i in drawn_idx] if values is not None else list(range(1, len(drawn) + 1))
        norm = Normalize(min(vals), max(vals) if max(vals) > min(vals) else min(vals) + 1)
    top = _top(drawn, eta_max) if drawn else 1.0
    for k, p in enumerate(drawn):
        keep = p.eta <= top
        if not p.success:
            style = dict(color=GREY, ls="--", lw=1.2)
        elif many:
            style = dict(color=cmap(norm(vals[k])), lw=0.9)
        elif single:
            style = dict(color="C0", lw=1.6)
        else:
            style = dict(color=f"C{k % 10}", lw=1.4)
        lab = p.label if (p.success or p.verdict in p.label) else f"{p.label} ({p.verdict})"
        for ax, f in zip(axes, ("u", "nu", "w")):
            ax.plot(getattr(p, f)[keep], p.eta[keep], label=lab, **style)
        H = p.height.get(1e-2, math.nan)
        if math.isfinite(H) and H <= top:
            if single:
                for ax in axes:
                    ax.axhline(H, color="0.25", ls=":", lw=1.0)
                axes[1].annotate(r"$H(10^{-2})$", (1.0, H), xycoords=("axes fraction", "data"),
                                 xytext=(-3, 3), textcoords="offset points", ha="right", va="bottom", fontsize=8)
            else:                                   # H of each state: a tick on the nu panel at nu = 1e-2
                axes[1].plot([1e-2], [H], marker="_", ms=12, mew=2, color=style["color"])
    for ax, f in zip(axes, ("u", "nu", "w")):
        ax.set_xlabel(FIELD_LABELS[f], fontsize=10)
        ax.set_title(PANEL_TITLES[f], fontsize=9, loc="left")
        _style(ax)
    axes[0].set_ylabel(ETA_LABEL, fontsize=10)
    axes[0].set_ylim(0, top)
    if single:
        p = drawn[0]
        if title is None:
            title = f"{p.name} · reading {p.reading} · {state_words(p)}\n{_scene_line(p.params)}\n{numbers_line(p)}"
    elif drawn and not many:            # the legend below the panels, clear of the curves
        ncol = min(len(drawn), 3)
        legend_rows = -(-len(drawn) // ncol)
        handles, texts = axes[0].get_legend_handles_labels()
        fig.legend(handles, texts, loc="lower center", ncol=ncol, fontsize=8, frameon=False,
                   bbox_to_anchor=(0.5, (0.2 + 0.25 * len(notes)) / fig.get_figheight() if notes else 0.0))
        if title is None:
            title = ", ".join(sorted({p.name for p in drawn}))
    fig.suptitle(title or "", fontsize=10)
    bottom = 0.0
    if notes:
        bottom = (0.2 + 0.25 * len(notes)) / fig.get_figheight()
    if drawn and not many and not single:
        bottom += (0.1 + 0.2 * legend_rows) / fig.get_figheight()
        fig.text(0.01, 0.01, "\n".join(_wrap(n, 170) for n in notes), fontsize=8, va="bottom", ha="left",
                 color="0.25")
    if many:                    # a colour scale instead of a legend of dozens of entries
        from matplotlib.cm import ScalarMappable
        lo = max(bottom + 0.1, 0.13)
        fig.subplots_adjust(left=0.06, right=0.9, top=0.84, bottom=lo, wspace=0.08)
        cax = fig.add_axes((0.915, lo, 0.012, 0.84 - lo))
        cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax)
        cb.set_label(param_axis(param) if (param and values is not None) else "curve number", fontsize=9)
        cb.ax.tick_params(labelsize=8)
    else:
        fig.tight_layout(rect=(0, bottom, 1, 1))
    return fig


def _wrap(text, width):
    import textwrap
    return "\n".join(textwrap.wrap(text, width)) or text


def plot_profiles(sols, path: Path, labels=None, eta_max=None, title=None, values=None, param=None,
                  notes=(), states=None) -> Path:
    """:func:`profiles_figure`, saved to ``path``."""
    return _save(profiles_figure(sols, labels=labels, eta_max=eta_max, title=title, values=values,
                                 param=param, notes=notes, states=states), path)


def plot_solution(sol, path=None, title=None) -> Figure:
    """The profile picture of one state (u, nu, w against eta, as ``chute solve``'s profile.png):
    the matplotlib Figure, saved to ``path`` if given.  Drawn on an Agg canvas of its own;
    matplotlib's global backend and pyplot are left alone.  Also ``bvp_chute.plot_solution``."""
    fig = profiles_figure([sol], title=title)
    if path is not None:
        _save(fig, path)
    return fig


def sweep_figure(param, values, items, name="", reading="") -> Figure:
    """A sweep's overlay (profiles.png): one curve per value, labelled ``α = 20.7°``."""
    try:
        texts = value_texts(values)
    except ValueError:                         # a folder of an earlier version with a value twice
        texts = [f"{v:g}" for v in values]
    labels = [param_label(param, v, t) for v, t in zip(values, texts)]
    title = f"{name} · reading {reading}: sweep in {param_axis(param)}, {len(values)} values"
    return profiles_figure(items, labels=labels, title=title, values=list(values), param=param)


def states_figure(items, name="", reading="") -> Figure:
    """All states of ``solve --all`` overlaid (all_states.png), each labelled with class, regime, slip."""
    profs = [_as_profile(x, state=k) for k, x in enumerate(items, 1)]
    labels = []
    for k, p in enumerate(profs, 1):
        st = p.state if p.state is not None else k
        labels.append(f"state {st}: {p.regime} {p.verdict}, slip {p.slip_velocity:.3g}")
    n_flow = sum(p.success for p in profs)
    title = (f"{name} · reading {reading}: every steady state found ({len(profs)}; {n_flow} flowing)\n"
             + (_scene_line(profs[0].params) if profs else ""))
    return profiles_figure(profs, labels=labels, title=title)


# ---------------------------------------------------------------- branches

def _segments(mask_keep, breaks):
    """Index runs of consecutive True in ``mask_keep`` that do not cross a break (break i: between i and i+1)."""
    runs, cur = [], []
    for i, k in enumerate(mask_keep):
        if k:
            cur.append(i)
        if cur and (not k or i in breaks):
            runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)
    return runs


def _gaps(x, ys, factor=5.0):
    """Breaks between consecutive points far apart in the drawn plane relative to the typical step."""
    if len(x) < 3:
        return set()
    span = lambda a: (np.nanmax(a) - np.nanmin(a)) or 1.0       # noqa: E731
    d = np.abs(np.diff(x)) / span(x)
    for y in ys:
        d = np.hypot(d, np.abs(np.diff(y)) / span(y))
    typical = np.nanmedian(d)
    return {int(i) for i in np.nonzero(d > max(factor * typical, 0.03))[0]}


def branch_figure(branch, y: str = "flow_rate", title: str | None = None, name: str = "",
                  reading: str = "") -> Figure:
    """A bifurcation diagram: ``y`` (a key of ``BRANCH_Y``) and the slip velocity against the parameter.

    The two arms (followed down and up from the start) in two colours, solid where the state is
    linearly stable, dashed where it is unstable, dotted where its stability is not known (the
    ``stable`` column); the start marked, each fold marked and labelled; the line is broken where
    consecutive points lie far apart; points that are not flows are grey crosses on a dashed grey line.
    """
    b = branch if isinstance(branch, BranchData) else branch_data(branch, name, reading)
    name, reading = b.name or name, b.reading or reading
    second = "slip_velocity" if y != "slip_velocity" else "flow_rate"
    x = b.value
    s = b.arclength
    flowing = np.array([v == "flowing" for v in b.verdict])
    cols = [b.columns.get(BRANCH_Y[q][0], np.full(len(x), np.nan)) for q in (y, second)]
    breaks = _gaps(x, cols)
    start = int(np.argmin(np.abs(s))) if len(s) else None
    fig = _figure(figsize=(11, 4.4))
    axes = fig.subplots(1, 2)
    arms = [("down from start", "C1", s <= 0), ("up from start", "C0", s >= 0)]
    stab = np.asarray(b.columns.get("stable", np.full(len(x), np.nan)), dtype=float)
    kinds = (("-", stab == 1, ""), ("--", stab == 0, ", unstable"), (":", ~np.isfinite(stab), ", stability not known"))
    for ax, q, yv in zip(axes, (y, second), cols):
        for lab, colour, arm in arms:
            for ls, kind, words in kinds:
                first = True
                keep = arm & flowing
                for run in _segments(keep & kind, breaks):
                    nxt = run[-1] + 1            # join the next point (of another kind) so the arm is unbroken
                    if nxt < len(x) and keep[nxt] and run[-1] not in breaks:
                        run = run + [nxt]
                    ax.plot(x[run], yv[run], ls, color=colour, lw=1.4, marker=".", ms=3,
                            label=(lab + words) if first else None)
                    first = False
        first = True
        for run in _segments(~flowing, breaks):
            ax.plot(x[run], yv[run], "--", color=GREY, lw=1, marker="x", ms=4,
                    label="not a flow (near-packed, plug or nonphysical)" if first else None)
            first = False
        if start is not None:
            ax.plot([x[start]], [yv[start]], "*", color="k", ms=11, zorder=5,
                    label=f"start ({param_label(b.param, x[start])})")
        for k, fo in enumerate(b.folds):
            v = fo["value"]
            col = BRANCH_Y[q][0]
            fy = fo.get(col, fo.get(q))
            if fy is None or not np.isfinite(fy):
                fy = yv[int(np.nanargmin(np.abs(x - v)))] if len(x) else np.nan
            ax.axvline(v, color="r", ls=":", lw=0.9)
            ax.plot([v], [fy], "D", mfc="none", mec="r", ms=8, mew=1.4, zorder=6, label="fold" if k == 0 else None)
            ax.annotate(f"fold {param_label(b.param, round(v, 4))}", (v, fy), xytext=(6, -12),
                        textcoords="offset points", fontsize=8, color="r")
        ax.set_xlabel(param_axis(b.param), fontsize=10)
        fin = yv[np.isfinite(yv)]
        log = fin.size > 1 and np.all(fin > 0) and fin.max() > 100 * fin.min()
        if log:                  # a branch that runs off to large values: a log scale keeps the rest readable
            ax.set_yscale("log")
        ax.set_ylabel(BRANCH_Y[q][1] + (" (log scale)" if log else ""), fontsize=10)
        _style(ax)
    axes[0].legend(fontsize=8, loc="best", framealpha=0.9)
    if title is None:
        folds = ", ".join(param_label(b.param, round(f["value"], 4)) for f in b.folds)
        own = b.columns["fold"] != 1 if "fold" in b.columns else np.ones(len(x), bool)   # not the fold refinements
        n_pts, n_flow = int(own.sum()), int((flowing & own).sum())
        head = f"{name} · reading {reading}: " if name else ""
        start_words = ""
        if start is not None:
            reg = "dense" if b.columns.get("max_nu", [0] * len(x))[start] >= 0.3 else "dilute"
            start_words = f" from a {reg} {b.verdict[start]} start at {param_label(b.param, x[start])}"
        title = (f"{head}branch in {param_axis(b.param)}{start_words}\n{n_pts} points ({n_flow} flowing)"
                 + (f"; {'fold' if len(b.folds) == 1 else 'folds'} at {folds}" if folds else "; no fold in the window"))
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def plot_branch(branch, path: Path, title="", y: str = "flow_rate", reading: str = "") -> Path:
    """:func:`branch_figure` saved to ``path``; ``title`` is the scene's name."""
    return _save(branch_figure(branch, y=y, name=title, reading=reading), path)


# ---------------------------------------------------------------- the cross-check

def crosscheck_figure(paper, sol, title="") -> Figure:
    """u, nu, w against eta: collocation (line) and the §5 scheme (markers) above, and their
    difference (§5 scheme minus collocation, at the scheme's nodes) below."""
    H4 = sol.height[1e-4] if sol.success else math.nan
    top = min(H4 * 1.1 if np.isfinite(H4) else sol.eta[-1], sol.eta[-1])
    fig = _figure(figsize=(11, 7.2))
    axs = fig.subplots(2, 3, sharey=True)
    sel = paper.eta <= top
    e = paper.eta[sel]
    ref = sol(e)
    m = sol.eta <= top
    n = paper.options.n
    for j, k in enumerate(("u", "nu", "w")):
        ax, dx = axs[0, j], axs[1, j]
        ax.plot(getattr(sol, k)[m], sol.eta[m], "-", color="C0", lw=1.5, label="collocation")
        ax.plot(getattr(paper, k)[sel], e, ".", color="C3", ms=3, label=f"§5 scheme (n = {n})")
        ax.set_xlabel(FIELD_LABELS[k], fontsize=10)
        ax.set_title(PANEL_TITLES[k], fontsize=9, loc="left")
        diff = getattr(paper, k)[sel] - ref[k]
        dx.plot(diff, e, "-", color="C3", lw=1.2, marker=".", ms=2)
        dx.axvline(0, color="0.3", lw=0.8)
        scale = np.max(np.abs(ref[k])) or 1.0
        sym = {"u": "u", "nu": r"\nu", "w": "w"}[k]
        dx.set_xlabel(rf"$\Delta {sym}$ = §5 scheme $-$ collocation", fontsize=9)
        dx.text(0.97, 0.97, f"max |Δ| = {np.max(np.abs(diff)):.2g}\n({np.max(np.abs(diff)) / scale:.1e} of max)",
                transform=dx.transAxes, ha="right", va="top", fontsize=8,
                bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
        dx.ticklabel_format(axis="x", style="sci", scilimits=(-3, 3))
        dx.xaxis.get_offset_text().set_fontsize(8)
        for a in (ax, dx):
            _style(a)
    for a in axs[:, 0]:
        a.set_ylabel(ETA_LABEL, fontsize=10)
    axs[0, 0].set_ylim(0, top)
    axs[0, 0].legend(fontsize=8, loc="upper left")
    p = from_solution(sol)
    fig.suptitle(f"{title or p.name} · reading {p.reading}: the {p.regime} state, the paper's §5 scheme "
                 f"(n = {n}) against collocation\n{_scene_line(p.params)}", fontsize=10)
    fig.tight_layout()
    return fig


def plot_crosscheck(paper, sol, path, title="") -> Path:
    return _save(crosscheck_figure(paper, sol, title=title), path)


__all__ = ["BRANCH_Y", "FIELD_LABELS", "MAX_LEGEND", "branch_figure", "crosscheck_figure", "param_axis",
           "param_label", "plot_branch", "plot_crosscheck", "plot_profiles", "plot_solution", "profiles_figure",
           "state_words", "states_figure", "sweep_figure"]
