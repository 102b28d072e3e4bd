"""Writing a solution: profile.csv, summary.json and a three-panel profile.png."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .solution import Solution

PROFILE_COLUMNS = ("eta", "u", "nu", "w", "N", "S", "K", "production", "dissipation")


def write_profile_csv(sol: Solution, path: Path) -> Path:
    data = np.column_stack([getattr(sol, c) for c in PROFILE_COLUMNS]) if sol.success else \
        np.empty((0, len(PROFILE_COLUMNS)))
    np.savetxt(path, data, delimiter=",", header=",".join(PROFILE_COLUMNS), comments="", fmt="%.12e")
    return path


def write_summary_json(sol: Solution, path: Path, extra: dict | None = None) -> Path:
    d = sol.summary()
    d["scene"] = sol.scene.name
    if extra:
        d.update(extra)
    path.write_text(json.dumps(d, indent=2) + "\n")
    return path


def plot_profiles(sols, path: Path, labels=None, eta_max=None) -> Path:
    """u, nu and w against eta/d, as in the paper's figures (a), (b), (c)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sols = [s for s in sols if s.success]
    labels = labels or [s.scene.name for s in sols]
    fig, axes = plt.subplots(1, 3, figsize=(11, 4.2), sharey=True)
    for s, lab in zip(sols, labels):
        top = eta_max or (s.height[1e-3] * 1.15 if np.isfinite(s.height[1e-3]) else s.eta[-1])
        keep = s.eta <= top
        for ax, f in zip(axes, ("u", "nu", "w")):
            ax.plot(getattr(s, f)[keep], s.eta[keep], label=lab)
    for ax, t in zip(axes, (r"(a) $\hat u$", r"(b) $\nu$", r"(c) $w = \hat k^{1/2}$")):
        ax.set_xlabel(t)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"$\eta = y/d$")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_solution(sol: Solution, out_dir, extra=None) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [write_profile_csv(sol, out / "profile.csv"), write_summary_json(sol, out / "summary.json", extra)]
    if sol.success:
        paths.append(plot_profiles([sol], out / "profile.png"))
    return paths
