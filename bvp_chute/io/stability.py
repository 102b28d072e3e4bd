"""What ``chute stability`` writes: summary.json (every census state with its stability) and
stability.png: per state, its spectrum near the imaginary axis (discrete eigenvalues marked, the free
surface's continuum drawn as the interval it fills) and the eigenfunction of its leading mode
(nu, v, u, w against the material above, m/M, each scaled to its largest magnitude)."""
from __future__ import annotations

import math

import numpy as np

from .plots import GREY, new_figure as _figure, style_axes as _style

FIELD_STYLE = {"nu": ("C0", "nu"), "v": ("C3", "v (normal)"), "u": ("C1", "u"), "w": ("C2", "w")}


def stability_figure(scene, pairs):
    """``pairs``: [(CensusState, Stability)], one row of two panels each."""
    rows = max(len(pairs), 1)
    fig = _figure(figsize=(10.5, 3.0 * rows + 0.6))
    if not pairs:
        ax = fig.add_subplot(1, 1, 1)
        ax.text(0.5, 0.5, f"{scene.name}: no steady state at this holdup", ha="center", va="center",
                transform=ax.transAxes)
        ax.set_axis_off()
        return fig
    for k, (st, sb) in enumerate(pairs):
        a1 = fig.add_subplot(rows, 2, 2 * k + 1)
        a2 = fig.add_subplot(rows, 2, 2 * k + 2)
        _spectrum(a1, st, sb)
        _mode(a2, st, sb)
    fig.suptitle(f"{scene.name} ({scene.model.label}): linear stability of every steady state at holdup "
                 f"{pairs[0][0].holdup:.4g}", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return fig


def _verdict(sb):
    if sb.status == "failed":
        return "failed"
    if sb.stable is None:
        return "sign uncertain"
    return "stable" if sb.stable else f"unstable ({sb.unstable_eigenvalues})"


def _spectrum(ax, st, sb):
    ax.axvline(0.0, color=GREY, lw=0.8)
    ax.axhline(0.0, color=GREY, lw=0.5)
    title = f"{st.verdict}, slip {st.slip_velocity:.4g}: {_verdict(sb)}"
    if sb.status == "failed":
        ax.text(0.5, 0.5, sb.message, ha="center", va="center", transform=ax.transAxes, wrap=True, fontsize=7)
        ax.set_title(title, fontsize=9)
        return
    ev = np.array(sb.eigenvalues)
    g = sb.growth_rate
    # symmetric-log in Re s: the leading eigenvalue (often ~1e-3) and the next ones (~1) both visible
    lin = max(abs(g) / 2, 1e-8)
    span = max(2 * max(abs(z.real) for z in ev), 10 * abs(g))
    lo, hi = sb.essential_spectrum
    ax.plot([max(lo, -span), min(hi, 0.0)], [0, 0], color="C7", lw=3, alpha=0.45, solid_capstyle="butt",
            label=f"continuum (free surface), to {lo:.3g}", zorder=1)
    ax.plot(ev.real, ev.imag, "o", ms=5, mfc="none", color="C0", label="discrete eigenvalues", zorder=2)
    ax.plot([g], [sb.leading.eigenvalue.imag], "o", ms=6, color="C3" if g > 0 else "C0",
            label=f"leading: {g:.4g}", zorder=3)
    ax.set_xscale("symlog", linthresh=lin)
    ax.set_xlim(-span, span)
    k0, k1 = math.ceil(math.log10(lin)) + 1, math.floor(math.log10(span))
    step = max(1, (k1 - k0 + 1) // 3)
    dec = [10.0 ** k for k in range(k0, k1 + 1, step)]
    ax.set_xticks([-v for v in reversed(dec)] + [0.0] + dec)
    ax.set_xticklabels([f"-1e{round(math.log10(v))}" for v in reversed(dec)] + ["0"]
                       + [f"1e{round(math.log10(v))}" for v in dec], fontsize=7)
    im = max([abs(z.imag) for z in ev] + [lin])
    ax.set_ylim(-1.15 * im, 1.15 * im)
    ax.set_xlabel(f"Re s  [(g/d)^1/2], symmetric log (linear within {lin:.1g})")
    ax.set_ylabel("Im s")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    _style(ax)


def _mode(ax, st, sb):
    if sb.leading is None:
        ax.set_axis_off()
        return
    md = sb.leading
    x = md.m / md.m[-1]
    for name, (col, lab) in FIELD_STYLE.items():
        f = np.asarray(md.fields[name])
        f = f.real if np.iscomplexobj(f) else f
        s = np.max(np.abs(f))
        if s > 0 and math.isfinite(s):
            ax.plot(x, f / s, color=col, lw=1.3, label=f"{lab} (x {s:.2g})")
    ax.axhline(0.0, color=GREY, lw=0.5)
    ax.set_xlabel("m / M  (free surface 0, wall 1)")
    ax.set_ylabel("leading mode, scaled")
    z = md.eigenvalue
    ax.set_title(f"leading mode s = {z.real:.5g}" + ("" if z.imag == 0 else f" {z.imag:+.3g}i")
                 + f" (grid change {md.relative_change:.1e})", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    _style(ax)


__all__ = ["stability_figure"]
