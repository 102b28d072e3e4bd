"""Summaries across committed cases: the inclination sweeps and the stiffness check.

Usage::

    python validation/dem/summarise.py sweeps
    python validation/dem/summarise.py stiffness BASE_NAME   # e.g. bumpy_mu0.1_a18
    python validation/dem/summarise.py table                 # markdown table of all cases

``sweeps`` writes ``data/sweeps.json`` (verdict and key numbers per alpha for each bumpy
family) and ``figures/sweeps.png`` (the mean velocity and kinetic energy against time of
every run, coloured by verdict). ``stiffness`` reads BASE_NAME, BASE_NAME_kn0.5 and
BASE_NAME_kn2 and writes ``data/stiffness.json`` (key numbers and their changes relative
to the reference kn) and ``figures/stiffness.png`` (the three profiles). Reads only the
committed CSV/JSON (no LAMMPS).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import dem_data  # noqa: E402
from analyse import save_small_png  # noqa: E402

HERE = Path(__file__).resolve().parent
COLORS = {"stopped": "tab:gray", "steady": "tab:green", "accelerating": "tab:red",
          "transient": "tab:orange"}
KEYS = ["mean_velocity", "bulk_nu", "mean_nu", "slip_velocity", "surface_velocity",
        "ke_per_sphere"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def sweeps() -> dict:
    """Write the sweep table and figure; return the table."""
    table = {}
    fams = sorted(dem_data.SWEEPS)
    plt = _plt()
    fig, ax = plt.subplots(2, len(fams), figsize=(6.5 * len(fams), 7.5), squeeze=False)
    for j, fam in enumerate(fams):
        rows = []
        for name in dem_data.SWEEPS[fam]:
            m = dem_data.load_case(name)["meta"]
            a = m["parameters"]["alpha_deg"]
            row = dict(name=name, alpha_deg=a, verdict=m["verdict"], t_end=m["t_end"],
                       steady_window=m["steady_window"],
                       H_nu_1e2=m["H"]["nu=0.01"])
            row.update({k: m.get(k) for k in KEYS})
            rows.append(row)
            ts = m["timeseries"]
            col = COLORS[m["verdict"]]
            floor = 1e-4  # a stopped bed: drawn at the floor of the log axis
            ts = dict(ts, u=np.maximum(np.abs(ts["u"]), floor), ke=np.maximum(ts["ke"], floor))
            ax[0, j].plot(ts["t"], ts["u"], color=col, lw=1)
            ax[0, j].text(ts["t"][-1], ts["u"][-1], f" {a:g}", color=col, fontsize=8,
                          va="center")
            ax[1, j].plot(ts["t"], ts["ke"], color=col, lw=1)
            ax[1, j].text(ts["t"][-1], ts["ke"][-1], f" {a:g}", color=col, fontsize=8,
                          va="center")
        table[fam] = rows
        mu = fam.split("_mu")[1]
        ax[0, j].set_title(f"bumpy base, r = 0.9, mu = {mu}: labels = alpha (deg)")
        ax[0, j].set_ylabel("mean u / (g d)$^{1/2}$")
        ax[1, j].set_ylabel("kinetic energy per sphere / (m g d)")
        ax[1, j].set_xlabel("t / (d/g)$^{1/2}$")
        from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter
        for a_ in ax[:, j]:
            a_.set_yscale("log")
            lo, hi = a_.get_ylim()
            subs = (1.0, 2.0, 5.0) if hi / lo < 1e3 else (1.0,)
            a_.yaxis.set_major_locator(LogLocator(subs=subs))
            a_.yaxis.set_major_formatter(FormatStrFormatter("%g"))
            a_.yaxis.set_minor_formatter(NullFormatter())
            a_.grid(alpha=0.3, which="both")
    for v, c in COLORS.items():
        ax[0, 0].plot([], [], color=c, label=v)
    ax[0, 0].legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    save_small_png(fig, HERE / "figures" / "sweeps.png")
    plt.close(fig)
    out = dict(description="bumpy-base inclination sweeps (summarise.py sweeps)",
               families=table, command="python validation/dem/summarise.py sweeps")
    (HERE / "data" / "sweeps.json").write_text(json.dumps(out, indent=1) + "\n")
    for fam, rows in table.items():
        print(fam)
        for r in rows:
            print(f"  {r['alpha_deg']:5g} {r['verdict']:12s} u {r['mean_velocity']:.3f} "
                  f"bulk nu {r['bulk_nu']}")
    return out


def stiffness(base: str) -> dict:
    """Write the stiffness table and figure for BASE, BASE_kn0.5 and BASE_kn2."""
    names = [f"{base}_kn0.5", base, f"{base}_kn2"]
    cases = [dem_data.load_case(n) for n in names]
    ref = cases[1]["meta"]
    runs = []
    for n, c in zip(names, cases):
        m = c["meta"]
        row = dict(name=n, kn=m["parameters"]["kn"], kn_factor=m["parameters"]["kn_factor"],
                   dt=m["parameters"]["dt"], verdict=m["verdict"],
                   steady_window=m["steady_window"],
                   mean_velocity_se=m.get("mean_velocity_se"))
        for k in KEYS:
            row[k] = m.get(k)
            if m.get(k) is not None and ref.get(k):
                row[k + "_rel_change"] = m[k] / ref[k] - 1.0
        # how much 100-time-unit means wander within one run (windows sliding by 50 over
        # the last 300 time units, none before t = 150): the scale to judge changes by
        ts = m["timeseries"]
        t, u, ke = (np.array(ts[k]) for k in ("t", "u", "ke"))
        wins = [(a, float(u[(t >= a) & (t < a + 100)].mean()),
                 float(ke[(t >= a) & (t < a + 100)].mean()))
                for a in np.arange(max(150.0, m["t_end"] - 300), m["t_end"] - 99, 50)]
        row["window_means_u"] = [w[1] for w in wins]
        row["window_means_ke"] = [w[2] for w in wins]
        row["window_starts"] = [float(w[0]) for w in wins]
        runs.append(row)
    out = dict(description="stiffness check: kn halved and doubled (summarise.py stiffness)",
               base=base, runs=runs,
               command=f"python validation/dem/summarise.py stiffness {base}")
    (HERE / "data" / "stiffness.json").write_text(json.dumps(out, indent=1) + "\n")
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(12, 4.6), sharey=True)
    for c, n in zip(cases, names):
        m = c["meta"]
        ok = c["n_centres"] > 1e-3
        lab = f"kn = {m['parameters']['kn']:.3g}, dt = {m['parameters']['dt']:.3g}"
        for a, key in zip(ax, ("u", "nu", "w")):
            sel = ok if key != "nu" else np.ones_like(ok)
            a.plot(c[key][sel], c["eta"][sel], lw=1, label=lab)
            a.fill_betweenx(c["eta"][sel], c[key][sel] - 2 * np.nan_to_num(c[key + "_se"][sel]),
                            c[key][sel] + 2 * np.nan_to_num(c[key + "_se"][sel]), alpha=0.2)
    for a, lab in zip(ax, ("u / (g d)$^{1/2}$", r"$\nu$", "w = (k / g d)$^{1/2}$")):
        a.set_xlabel(lab)
        a.grid(alpha=0.3)
    ax[0].set_ylabel(r"$\eta$ / d")
    ax[0].legend(fontsize=8)
    fig.suptitle(f"stiffness check on {base} (bands: $\\pm$ 2 s.e.)", fontsize=10)
    fig.tight_layout()
    save_small_png(fig, HERE / "figures" / "stiffness.png")
    plt.close(fig)
    for r in runs:
        print(r["name"], {k: (round(r[k], 4) if isinstance(r.get(k), float) else r.get(k))
                          for k in ["verdict"] + KEYS})
    return out


def table() -> str:
    """A markdown table of every committed case (for README.md)."""
    head = ("| case | start | N | Lx x Ly | holdup | verdict | t_end | window | drift u / 100 t | below wall tops | "
            "bulk nu | mean nu | mean u | slip | u(eta=0) | surface u | H(1e-2) | H(1e-3) | wall s |")
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]

    def f(x, fmt="{:.3f}"):
        return "-" if x is None else fmt.format(x)
    for name in dem_data.ALL_CASES:
        if not (dem_data.DATA / f"{name}.json").exists():
            lines.append(f"| {name} | (not run) |")
            continue
        m = dem_data.load_case(name)["meta"]
        win = m["steady_window"] or m["profile_window"]
        drift = dem_data.drift_per_100tau(m)["u_rel"] if m["verdict"] != "stopped" else None
        lines.append(
            f"| {name} | {m.get('variant', {}).get('start', 'rest')} | {m['n_flow']} | "
            f"{m['box']['lx']:.3f} x {m['box']['ly']:.3f} | "
            f"{m['holdup']:.4f} | {m['verdict']} | {m['t_end']:.0f} | "
            f"{win[0]:.0f}-{win[1]:.0f} | {f(None if drift is None else 100 * drift, '{:+.1f} %')} | "
            f"{f(m.get('spheres_below_eta0'), '{:.1f}')} | {f(m['bulk_nu'])} | {f(m['mean_nu'])} | "
            f"{f(m['mean_velocity'], '{:.2f}')} | {f(m['slip_velocity'], '{:.2f}')} | "
            f"{f(m['u_at_eta0'], '{:.2f}')} | {f(m['surface_velocity'], '{:.2f}')} | "
            f"{f(m['H']['nu=0.01'], '{:.1f}')} | {f(m['H']['nu=0.001'], '{:.1f}')} | "
            f"{m['wall_clock_s']:.0f} |")
    out = "\n".join(lines)
    print(out)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="what", required=True)
    sub.add_parser("sweeps")
    sub.add_parser("table")
    s = sub.add_parser("stiffness")
    s.add_argument("base")
    args = p.parse_args(argv)
    if args.what == "sweeps":
        sweeps()
    elif args.what == "table":
        table()
    else:
        stiffness(args.base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
