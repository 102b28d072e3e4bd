"""The model's own transient against the DEM's: figures 9 and 10's scene, started as the DEM runs start.

    python validation/dem/transient.py [--jobs 2]

Writes ``validation/dem/data/transient.json``, ``validation/dem/figures/transient_<case>.png`` (model
against DEM in time, one per DEM case), ``validation/dem/figures/transient_dense_state.png`` (the two
fates of figure 10's unstable dense state) and ``validation/results/transient.md`` (the numbers).

What is run (``bvp_chute.studies.transient``, the collocated unsteady balances in the mass coordinate,
Radau IIA with the analytic Jacobian):

* Rates.  From each census state of figure 10's scene plus eps times its leading eigenmode: the rate of
  log(deviation) fitted over [T/2, T] against the leading eigenvalue of the same grid, at two grids.
* Fates.  Figure 10's dense state (unstable) pushed by 1e-3 of its leading mode either way and
  integrated until it lands (a census state, or rest: ``ComingToRest``), and its dilute state (stable)
  perturbed generically, integrated 20000 (d/g)^(1/2).
* The DEM start.  The DEM runs (``cases.py``, ``run_case.py``) start with the flow spheres on a
  jittered cubic lattice (spacing lx/nx x ly/ny x 1.15 d, nx = floor(lx/1.15)), at rest on average, with
  velocities uniform in +-0.3 (g d)^(1/2) per component, gravity tilted from the start.  The model
  starts from u = v = 0, the lattice's solid fraction nu0 = (pi/6)/(ax ay 1.15) uniform over the height
  M/nu0 that holds the holdup (its jump to 0 at the free surface spread over the top 0.05 of mass,
  ``rest_start``), and the lattice's fluctuation energy: k = (1/2) <c^2> = (1/2) 3 (0.3^2/3), w0 =
  k^(1/2) = 0.2121 (g d)^(1/2) ((26): w^2 = k/(dg)).  Variants: w0 = 0.1 and 0.4, the surface spread
  0.02 and 0.15, grids n = 64 and 128, rtol 1e-6: the result must not hang on them.

Time: the DEM's LAMMPS runs use units lj with d = 1, g = 1 and the flow-sphere mass 1 (``cases.py``),
so its time unit is (d/g)^(1/2), the model's.  The DEM's time series (``timeseries`` in its JSON) are
means over blocks of 5 time units (the centre-of-mass velocity and the translational kinetic energy
per sphere, mean motion included); the model's mean velocity (1/M) int u dm and kinetic energy per unit
mass (1/M) int (u^2/2 + v^2/2 + w^2) dm are averaged over the same blocks.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bvp_chute.model import NU_M, scenes  # noqa: E402
from bvp_chute.solve.census import census  # noqa: E402
from bvp_chute.solve.problem import Problem  # noqa: E402
from bvp_chute.solve.unsteady import Columns, initial_from_solution  # noqa: E402
from bvp_chute.studies import transient as TR  # noqa: E402

#: the DEM cases and what the model runs of each
DEM_CASES = ("fig9_scene_m2.461", "fig10_scene_m6.216")
#: the main run's settings and the variants (name -> changes)
MAIN = dict(n=96, w0=None, surface_mass=0.05, rtol=1e-7)
VARIANTS = {"w0 = 0.1": dict(w0=0.1), "w0 = 0.4": dict(w0=0.4), "surface 0.02": dict(surface_mass=0.02),
            "surface 0.15": dict(surface_mass=0.15), "n = 64": dict(n=64), "n = 128": dict(n=128),
            "rtol 1e-6": dict(rtol=1e-6)}
#: the model's end time for a DEM start (it stops earlier when it comes to rest)
T_MODEL = 12000.0
#: times at which the runs are tabulated
TABLE_TIMES = (5.0, 20.0, 50.0, 100.0, 200.0, 500.0, 800.0, 1500.0, 3000.0)
#: relative difference of slip, mean velocity and H below which a transient has landed on a census state
LANDED = 1e-3


# ---------------------------------------------------------------------------------------------
# the pieces each worker runs
# ---------------------------------------------------------------------------------------------
def _case(name: str) -> dict:
    sys.path.insert(0, str(HERE))
    import dem_data
    from cases import make_case
    from model_side import model_scene
    meta = dem_data.load_case(name)["meta"]
    c = make_case(name)
    nx, ny = int(c["lx"] // 1.15), int(c["ly"] // 1.15)
    nu0 = (math.pi / 6.0) / ((c["lx"] / nx) * (c["ly"] / ny) * 1.15)
    w0 = math.sqrt(0.5 * 3.0 * 0.3 ** 2 / 3.0)
    return dict(meta=meta, case=c, scene=model_scene(meta), nu0=nu0, w0=w0,
                lattice=dict(nx=nx, ny=ny, ax=c["lx"] / nx, ay=c["ly"] / ny, az=1.15, layers=c["n_flow"] / (nx * ny)))


def _states(scene) -> list:
    out = []
    for st in census(scene).states:
        out.append(dict(verdict=st.verdict, slip_velocity=st.slip_velocity, mean_velocity=st.flow_rate / st.holdup,
                        height=st.height[1e-2], surface_velocity=st.surface_velocity))
    return out


def _saves(t_dem: float, t_end: float) -> np.ndarray:
    t = np.unique(np.concatenate([np.arange(0.0, 100.0, 0.125), np.arange(100.0, t_dem + 1e-9, 0.5),
                                  np.arange(math.ceil(t_dem / 10) * 10, t_end + 1e-9, 10.0)]))
    return t[t <= t_end]


def _on(t, every):
    return np.abs(t / every - np.round(t / every)) < 1e-9


def _series(tr, t_dem: float, every=(0.5, 10.0, 100.0), names=None) -> dict:
    """The scalar series, thinned: one per every[0] up to t = 100, every[1] up to the DEM's end t_dem,
    every[2] after (and the last)."""
    t = tr.t
    keep = (((t <= 100.0) & _on(t, every[0])) | ((t <= t_dem) & _on(t, every[1])) | _on(t, every[2])
            | (t == t[-1]))
    names = names or ("mean_velocity", "kinetic_energy", "fluctuation_energy", "slip_velocity", "surface_velocity",
                      "height")
    return {k: [None if not math.isfinite(x) else round(float(x), 7) for x in np.asarray(v)[keep]]
            for k, v in [("t", t)] + [(n, getattr(tr, n)) for n in names]}


def _at(tr, times) -> dict:
    out = {}
    for t in times:
        if t <= tr.t[-1]:
            j = int(np.argmin(np.abs(tr.t - t)))
            out[f"{t:g}"] = dict(t=float(tr.t[j]), mean_velocity=float(tr.mean_velocity[j]),
                                 kinetic_energy=float(tr.kinetic_energy[j]), slip_velocity=float(tr.slip_velocity[j]),
                                 height=float(tr.height[j]))
    return out


def landing(tr, states) -> dict:
    """Where a transient ended: the census state it sits on (slip, mean velocity and H within LANDED),
    rest (stopped by ComingToRest), or none (with its last numbers and drift)."""
    last = dict(t=float(tr.t[-1]), slip_velocity=float(tr.slip_velocity[-1]),
                mean_velocity=float(tr.mean_velocity[-1]), height=float(tr.height[-1]),
                max_nu=float(np.max(tr.fields(tr.t.size - 1)["nu"])), w_wall=float(tr.fields(tr.t.size - 1)["w"][-1]))
    j0 = int(np.searchsorted(tr.t, 0.9 * tr.t[-1]))
    if tr.t.size - j0 > 1 and tr.t[-1] > tr.t[j0]:
        last["dU_dt"] = float((tr.mean_velocity[-1] - tr.mean_velocity[j0]) / (tr.t[-1] - tr.t[j0]))
    if tr.status == "stopped" and "coming to rest" in tr.message:
        # the mean velocity falls linearly (a constant wall stress ratio): where it would reach 0
        t, U = tr.t, tr.mean_velocity
        sel = t >= t[-1] - max(0.2 * (t[-1] - t[0]), 1e-9)
        sel &= U < 0.5 * np.max(U)
        arrest = math.nan
        if sel.sum() >= 3:
            c = np.polyfit(t[sel], U[sel], 1)
            arrest = float(-c[1] / c[0]) if c[0] < 0 else math.nan
        return dict(fate="rest", state=None, last=last, arrest_time=arrest)
    best, bestdiff = None, math.inf
    for i, st in enumerate(states):
        diff = max(abs(last[k] / st[k] - 1.0) for k in ("slip_velocity", "mean_velocity", "height"))
        if diff < bestdiff:
            best, bestdiff = i, diff
    if tr.ok and best is not None and bestdiff < LANDED:
        st = states[best]
        diff = np.max([np.abs(getattr(tr, k) / st[k] - 1.0) for k in ("slip_velocity", "mean_velocity", "height")],
                      axis=0)
        out_at = np.nonzero(~(diff < LANDED))[0]           # NaN (no H) counts as outside
        landed_at = float(tr.t[out_at[-1] + 1]) if out_at.size else float(tr.t[0])
        return dict(fate="census state", state=best, verdict=st["verdict"], difference=bestdiff, last=last,
                    landed_at=landed_at)
    return dict(fate="none", state=None, nearest=best, difference=bestdiff, last=last)


def rates_task(which: int, n: int, eps: float, t_end: float = 3000.0) -> dict:
    sc = scenes.builtin("fig10")
    st = census(sc).states[which]
    cols = Columns(Problem.from_scene(sc, st.holdup), n)
    s = cols.steady(initial_from_solution(cols, st.solution))
    lam, q = TR.leading_mode(cols, s.y)
    tr = TR.integrate(sc, s.y + eps * q, t_end, columns=cols, rtol=1e-10, t_save=200)
    dev = tr.deviation(s.y)
    fit = TR.fit_rate(tr.t, dev, t_end / 2, t_end) if tr.ok else None
    return dict(state=st.verdict, n=n, eps=eps, t_end=t_end, eigenvalue=lam, status=tr.status, message=tr.message,
                fit=fit, relative=(fit["rate"] / lam - 1.0) if fit else None, seconds=tr.stats["seconds"],
                deviation_start=float(dev[0]), deviation_end=float(dev[-1]))


def dense_fate_task(sign: int, n: int = 128, eps: float = 1e-3, t_end: float = 80000.0) -> dict:
    sc = scenes.builtin("fig10")
    states = census(sc).states
    st = states[-1]
    cols = Columns(Problem.from_scene(sc, st.holdup), n)
    s = cols.steady(initial_from_solution(cols, st.solution))
    lam, q = TR.leading_mode(cols, s.y)
    # no wall-clock budget: where a run ends must not depend on the machine's load
    tr = TR.integrate(sc, s.y + sign * eps * q, t_end, columns=cols, rtol=1e-8, stop=TR.ComingToRest(cols, fraction=0.2))
    dev = tr.deviation(s.y)
    keep = np.unique(np.linspace(0, tr.t.size - 1, 400).astype(int))
    st_list = _states(sc)
    return dict(sign=sign, eps=eps, n=n, holdup=cols.M, eigenvalue=lam, status=tr.status, message=tr.message, stats=tr.stats,
                landing=landing(tr, st_list), states=st_list,
                series=dict(t=tr.t[keep].tolist(), mean_velocity=tr.mean_velocity[keep].tolist(),
                            slip_velocity=tr.slip_velocity[keep].tolist(), height=tr.height[keep].tolist(),
                            deviation=dev[keep].tolist()),
                momentum_defect=tr.momentum_budget()["defect"])


def stable_task(n: int = 64, size: float = 1e-3, t_end: float = 20000.0) -> dict:
    sc = scenes.builtin("fig10")
    st = census(sc).states[0]
    cols = Columns(Problem.from_scene(sc, st.holdup), n)
    s = cols.steady(initial_from_solution(cols, st.solution))
    lam, _ = TR.leading_mode(cols, s.y)
    k = cols.n + 1
    scale = TR.field_scale(cols, s.y)
    x = 2 * cols.m / cols.M - 1
    rng = np.random.default_rng(5)
    pert = np.concatenate([np.polynomial.legendre.legval(x, rng.standard_normal(4)) * scale[b * k] for b in range(4)])
    d = cols.differential
    tr = TR.integrate(sc, s.y + size * pert / np.max(np.abs(pert[d]) / scale[d]), t_end, columns=cols, rtol=1e-9,
                      t_save=400)
    dev = tr.deviation(s.y)
    return dict(state=st.verdict, n=n, size=size, t_end=t_end, eigenvalue=lam, status=tr.status,
                max_deviation=float(dev.max()), t_of_max=float(tr.t[int(np.argmax(dev))]), final_deviation=float(dev[-1]),
                tail_rate=TR.fit_rate(tr.t, dev, t_end / 2, t_end)["rate"],
                final_slip=float(tr.slip_velocity[-1]), census_slip=st.slip_velocity)


def dem_task(name: str, label: str, changes: dict) -> dict:
    info = _case(name)
    opts = {**MAIN, **changes}
    w0 = info["w0"] if opts["w0"] is None else opts["w0"]
    sc = info["scene"]
    cols = Columns(Problem.from_scene(sc), opts["n"])
    y0 = TR.rest_start(cols, info["nu0"], w0, opts["surface_mass"])
    t_dem = float(info["meta"]["t_end"])
    tr = TR.integrate(sc, y0, T_MODEL, columns=cols, rtol=opts["rtol"], t_save=_saves(t_dem, T_MODEL),
                      stop=TR.ComingToRest(cols, fraction=0.2))
    states = _states(sc)
    out = dict(case=name, label=label, options={**opts, "w0": w0}, nu0=info["nu0"], status=tr.status,
               message=tr.message, stats=tr.stats, landing=landing(tr, states), states=states, at=_at(tr, TABLE_TIMES))
    if label != "main":
        out["series"] = _series(tr, t_dem, every=(1.0, 20.0, 200.0), names=("mean_velocity",))
    if label == "main":
        ts = info["meta"]["timeseries"]
        every = float(ts["every"])
        blocks = []
        for t_d, u_d, ke_d in zip(ts["t"], ts["u"], ts["ke"]):
            a = every * math.floor(t_d / every)
            sel = (tr.t >= a) & (tr.t <= a + every)
            if sel.sum() >= 2 and tr.t[sel][-1] - tr.t[sel][0] >= 0.9 * every:
                tt = tr.t[sel]
                span = tt[-1] - tt[0]
                blocks.append(dict(t=t_d, dem_u=u_d, dem_ke=ke_d,
                                   model_u=float(np.trapezoid(tr.mean_velocity[sel], tt) / span),
                                   model_ke=float(np.trapezoid(tr.kinetic_energy[sel], tt) / span)))
        out["blocks"] = blocks
        out["series"] = _series(tr, t_dem)
        # the DEM is still accelerating at its end: the slopes of both over its last 100 time units
        t_d, u_d = np.array(ts["t"]), np.array(ts["u"])
        sel_d = t_d >= t_d[-1] - 100.0
        sel_m = (tr.t >= t_d[-1] - 100.0) & (tr.t <= t_d[-1])
        out["acceleration_at_dem_end"] = dict(
            window=[float(t_d[-1] - 100.0), float(t_d[-1])], dem=float(np.polyfit(t_d[sel_d], u_d[sel_d], 1)[0]),
            model=float(np.polyfit(tr.t[sel_m], tr.mean_velocity[sel_m], 1)[0]) if sel_m.sum() > 2 else None)
        mb, eb = tr.momentum_budget(), tr.energy_budget()
        out["momentum_defect"], out["energy_defect"] = mb["defect"], eb["defect"]
        out["lattice"] = info["lattice"]
        m = info["meta"]
        window = m["profile_window"]
        mid = 0.5 * (window[0] + window[1])
        sel = (tr.t >= window[0]) & (tr.t <= window[1])
        out["dem_window"] = dict(window=window, verdict=m["verdict"], dem=dict(
            mean_velocity=m["mean_velocity"], slip_velocity=m["slip_velocity"], height=m["H"]["nu=0.01"],
            ke_per_sphere=m["ke_per_sphere"]),
            model=(dict(mean_velocity=float(np.mean(tr.mean_velocity[sel])), slip_velocity=float(np.mean(tr.slip_velocity[sel])),
                        height=float(np.mean(tr.height[sel])), kinetic_energy=float(np.mean(tr.kinetic_energy[sel])))
                   if sel.any() else None), mid=mid)
        out["holdup"] = cols.M
        out["packed_height"] = cols.M / NU_M
    return out


# ---------------------------------------------------------------------------------------------
# figures and text
# ---------------------------------------------------------------------------------------------
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_case(res: dict, variants: list, path: Path):
    plt = _plt()
    name = res["case"]
    s = res["series"]
    t = np.array(s["t"])
    blocks = res["blocks"]
    td = np.array([b["t"] for b in blocks])
    meta_ts = json.loads((HERE / "data" / f"{name}.json").read_text())["timeseries"]
    t_dem, u_dem, ke_dem = (np.array(meta_ts[k]) for k in ("t", "u", "ke"))
    fig, ax = plt.subplots(2, 2, figsize=(12.5, 8.6))
    land = res["landing"]
    t_dem_end = float(t_dem[-1])
    t_show = max(t_dem_end, t[-1]) if land["fate"] == "rest" else t_dem_end
    a = ax[0, 0]
    a.plot(t_dem, u_dem, "o", ms=3, color="tab:red", label="DEM (5-unit block means)")
    a.plot(t, s["mean_velocity"], "-", color="k", lw=1.6, label="model, main run")
    for i, v in enumerate(variants):
        vs = v.get("series")
        if vs:
            a.plot(vs["t"], vs["mean_velocity"], "-", lw=0.8, color="tab:gray", alpha=0.8,
                   label=f"model, {len(variants)} variants (w0, surface, n, rtol)" if i == 0 else None)
    for st in res["states"]:
        if st["mean_velocity"] <= 1.15 * max(np.nanmax(u_dem), np.nanmax(s["mean_velocity"][: np.searchsorted(t, t_show) + 1])):
            a.axhline(st["mean_velocity"], ls=":", color="tab:blue", lw=1)
            a.text(t_show * 0.99, st["mean_velocity"], f"census {st['verdict']} {st['mean_velocity']:.3g}",
                   ha="right", va="bottom", fontsize=8, color="tab:blue")
    a.set_xlim(0, t_show)
    a.set_xlabel("t / (d/g)^1/2")
    a.set_ylabel("mean velocity (1/M) int u dm / (gd)^1/2")
    a.set_title("mean velocity, over the DEM's run")
    if land["fate"] == "rest":
        a.annotate(f"model at rest (extrapolated t = {land['arrest_time']:.0f})", (land["last"]["t"], land["last"]["mean_velocity"]),
                   xytext=(0.1, 0.3), textcoords="axes fraction", fontsize=8, arrowprops=dict(arrowstyle="->", lw=0.8))
    a.legend(fontsize=8, loc="lower right", framealpha=0.9)
    a = ax[0, 1]
    sel = t <= 100
    a.plot(t_dem[t_dem <= 100], u_dem[t_dem <= 100], "o", ms=4, color="tab:red", label="DEM")
    a.plot(td[td <= 100], [b["model_u"] for b in blocks if b["t"] <= 100], "s", ms=4, mfc="none", color="k",
           label="model, same blocks")
    a.plot(t[sel], np.array(s["mean_velocity"])[sel], "-", color="k", lw=1.2, label="model")
    a.set_xlim(0, 100)
    a.set_xlabel("t / (d/g)^1/2")
    a.set_ylabel("mean velocity / (gd)^1/2")
    a.set_title("the first 100 time units: collapse and start")
    a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(t_dem, ke_dem, "o", ms=3, color="tab:red", label="DEM ke per sphere")
    a.plot(t, s["kinetic_energy"], "-", color="k", lw=1.6, label="model (1/M) int (u^2/2 + v^2/2 + w^2) dm")
    a.plot(t, s["fluctuation_energy"], "--", color="k", lw=1.0, label="model, fluctuation part (1/M) int w^2 dm")
    a.set_xlim(0, t_show)
    a.set_yscale("log")
    a.set_xlabel("t / (d/g)^1/2")
    a.set_ylabel("kinetic energy per unit mass / (gd)")
    a.set_title("kinetic energy (mean + fluctuation)")
    a.legend(fontsize=8, loc="lower right")
    a = ax[1, 1]
    a.plot(t, s["height"], "-", color="tab:green", label="model H(1e-2)")
    a.plot(t, s["slip_velocity"], "-", color="tab:purple", label="model slip (u at the wall)")
    dw = res["dem_window"]
    a.errorbar([dw["mid"]], [dw["dem"]["height"]], xerr=[[dw["mid"] - dw["window"][0]], [dw["window"][1] - dw["mid"]]],
               fmt="o", color="tab:green", mfc="white", label="DEM H(1e-2), its last window")
    a.errorbar([dw["mid"]], [dw["dem"]["slip_velocity"]], xerr=[[dw["mid"] - dw["window"][0]], [dw["window"][1] - dw["mid"]]],
               fmt="o", color="tab:purple", mfc="white", label="DEM slip (first layer), its last window")
    for i, st in enumerate(res["states"]):
        a.axhline(st["height"], ls=":", color="tab:green", lw=0.8,
                  label="census states' H(1e-2)" if i == 0 else None)
    a.set_xscale("log")
    a.set_xlim(0.1, max(t[-1], dw["window"][1]) * 1.2)
    a.set_xlabel("t / (d/g)^1/2 (log)")
    a.set_ylabel("H(1e-2) / d,  slip / (gd)^1/2")
    fate = (f"comes to rest (t = {land['last']['t']:.0f})" if land["fate"] == "rest" else
            f"lands on the census {land.get('verdict')} state" if land["fate"] == "census state" else
            "on no census state at its end")
    a.set_title(f"the model's whole run: {fate}")
    a.legend(fontsize=8, loc="upper left")
    fig.suptitle(f"{name}: the model from the DEM's start (u = 0, nu = {res['nu0']:.4f}, w = {res['options']['w0']:.4f}) "
                 f"against the DEM", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_dense(fates: list, path: Path):
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    for f in fates:
        s = f["series"]
        ld = f["landing"]
        lab = (f"{'+' if f['sign'] > 0 else '-'}{f['eps']:g} q: "
               + (f"the census {ld['verdict']} state" if ld["fate"] == "census state" else ld["fate"]))
        ax[0].plot(s["t"], s["mean_velocity"], label=lab)
        ax[1].plot(s["t"], s["slip_velocity"], label=lab)
        ax[2].semilogy(s["t"], s["deviation"], label=lab)
    lam = fates[0]["eigenvalue"]
    tt = np.linspace(0, 5000, 50)
    ax[2].semilogy(tt, fates[0]["eps"] * np.exp(lam * tt), "k--", lw=1, label=f"eps exp(s t), s = {lam:.4g}")
    for st in fates[0]["states"]:
        ax[0].axhline(st["mean_velocity"], ls=":", color="gray", lw=1)
        ax[0].text(0, st["mean_velocity"], f" census {st['verdict']}", va="bottom", fontsize=8, color="gray")
        ax[1].axhline(st["slip_velocity"], ls=":", color="gray", lw=1)
    ax[0].set_ylabel("mean velocity / (gd)^1/2")
    ax[1].set_ylabel("slip velocity / (gd)^1/2")
    ax[2].set_ylabel("max relative deviation from the dense state")
    ax[2].set_title("the two sides coincide while linear", fontsize=9)
    t_landed = max((f["landing"].get("landed_at") or 0.0) for f in fates)
    for a in ax:
        a.set_xlabel("t / (d/g)^1/2")
        a.legend(fontsize=8)
        if t_landed > 0:
            a.set_xlim(0, 1.5 * t_landed)
    fig.suptitle("figure 10's scene: the unstable dense state pushed along its leading mode either way", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _g(x, d=4):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{d}g}"


def markdown(out: dict) -> str:
    L = ["# The model's own transient (issue 24, item 4)", "",
         "Generated by `python validation/dem/transient.py` (`bvp_chute.studies.transient`: the unsteady balances "
         "in the mass coordinate on a Chebyshev grid, Radau IIA with the analytic Jacobian, the wall's two "
         "conditions solved for (u_n, w_n) at every evaluation). Times in (d/g)^1/2, velocities in (gd)^1/2.", "",
         "## Rates: departure and decay at the leading eigenvalue", "",
         "From a census state of figure 10's scene (derived reading, holdup 6.216) plus eps times its leading "
         "eigenmode; rate = slope of log(max relative deviation) fitted over [T/2, T], T = 3000; eigenvalue of "
         "the same grid (`Columns.reduced`, `scipy.linalg.eig`).", "",
         "| state | n | eps | eigenvalue | measured rate | relative difference | log-line residual |",
         "|---|---|---|---|---|---|---|"]
    for r in out["rates"]:
        f = r["fit"] or {}
        L.append(f"| {r['state']} | {r['n']} | {r['eps']:+g} | {r['eigenvalue']:.6e} | {_g(f.get('rate'), 7)} | "
                 f"{_g(r['relative'], 2)} | {_g(f.get('straightness'), 2)} |")
    L += ["", "## Where the unstable dense state goes", ""]
    for f in out["dense_fates"]:
        land = f["landing"]
        last = land["last"]
        st = f["states"]
        side = "+" if f["sign"] > 0 else "-"
        if land["fate"] == "census state":
            s = st[land["state"]]
            L.append(f"* {side}{f['eps']:g} q (the faster side): lands on the census **{s['verdict']}** state (slip, "
                     f"mean velocity and H(1e-2) within {LANDED:g} of it from t = {land['landed_at']:.0f} on): at t = "
                     f"{last['t']:.0f} slip {last['slip_velocity']:.6g} (census {s['slip_velocity']:.6g}), mean velocity "
                     f"{last['mean_velocity']:.6g} (census {s['mean_velocity']:.6g}), H(1e-2) {last['height']:.5g} (census "
                     f"{s['height']:.5g}); largest relative difference {land['difference']:.1e}. {f['message']}.")
        elif land["fate"] == "rest":
            listed = "lists" if any(s["verdict"] == "static" for s in st) else "does not list"
            L.append(f"* {side}{f['eps']:g} q (the slower side): **comes to rest**, a packed static bed that the "
                     f"census {listed} (its states here: {', '.join(s['verdict'] for s in st)}): {f['message']}; "
                     f"the mean velocity falls linearly, extrapolated to 0 at t = {_g(land['arrest_time'], 5)}; slip "
                     f"{last['slip_velocity']:.3g}, H(1e-2) {last['height']:.5g} (packed height M/nu_m = "
                     f"{f['holdup'] / NU_M:.5g}).")
        else:
            L.append(f"* {side}{f['eps']:g} q: on no census state by t = {last['t']:.0f} ({f['status']}: {f['message']}); "
                     f"slip {last['slip_velocity']:.4g}, mean velocity {last['mean_velocity']:.4g}.")
    s = out["stable"]
    L += ["", f"The stable dilute state, perturbed generically (a smooth random perturbation, {s['size']:g} of each "
          f"field's scale, n = {s['n']}), integrated {s['t_end']:g}: the deviation grows transiently to "
          f"{s['max_deviation']:.3g} (at t = {s['t_of_max']:.0f}; the linearisation is not normal), then decays to "
          f"{s['final_deviation']:.2e}, at the rate {s['tail_rate']:.5e} over the second half (eigenvalue "
          f"{s['eigenvalue']:.5e}); final slip {s['final_slip']:.8g} (census {s['census_slip']:.8g}).", "",
          "## From the DEM's start, against the DEM", ""]
    for name in DEM_CASES:
        res = out["dem"][name]["main"]
        var = out["dem"][name]["variants"]
        land = res["landing"]
        lat = res["lattice"]
        L += [f"### {name}", "",
              f"Start: u = v = 0, nu0 = {res['nu0']:.4f} (the lattice: {lat['nx']} x {lat['ny']} sites of "
              f"{lat['ax']:.4f} x {lat['ay']:.4f} x {lat['az']} d, {lat['layers']:.2f} layers) over the height "
              f"{res['holdup'] / res['nu0']:.3f} d that holds the holdup {res['holdup']:.4g}, w0 = "
              f"{res['options']['w0']:.4f}; n = {res['options']['n']}, rtol {res['options']['rtol']:g}. "
              f"Census states of the scene: " + "; ".join(
                  f"{s['verdict']} (mean velocity {s['mean_velocity']:.4g}, slip {s['slip_velocity']:.4g}, H(1e-2) "
                  f"{s['height']:.4g})" for s in res["states"]) + ".", "",
              f"Run: {res['status']}: {res['message']} ({res['stats']['steps']} steps, {res['stats']['seconds']:.0f} s). "
              f"Budgets from the saved fields: momentum defect {res['momentum_defect']:.1e}, energy {res['energy_defect']:.1e}.",
              ""]
        last = land["last"]
        if land["fate"] == "census state":
            s = res["states"][land["state"]]
            L.append(f"**Where it goes:** onto the census **{s['verdict']}** state (slip, mean velocity and H(1e-2) "
                     f"within {LANDED:g} of it from t = {land['landed_at']:.0f} on): at t = {last['t']:.0f} slip "
                     f"{last['slip_velocity']:.6g} (census {s['slip_velocity']:.6g}), mean velocity "
                     f"{last['mean_velocity']:.6g} (census {s['mean_velocity']:.6g}), H(1e-2) {last['height']:.5g} "
                     f"(census {s['height']:.5g}).")
        elif land["fate"] == "rest":
            L.append(f"**Where it goes:** the column collapses onto the wall to a packed bed (max nu "
                     f"{last['max_nu']:.6f}, H(1e-2) {last['height']:.5g}; packed height M/nu_m = "
                     f"{res['packed_height']:.5g}) and **comes to rest**: its mean velocity falls linearly, extrapolated "
                     f"to 0 at t = {_g(land['arrest_time'], 4)} ({res['message']}). "
                     + ("The census lists no static state for this scene (its states: "
                        + ", ".join(s["verdict"] for s in res["states"]) + ")"
                        if all(s["verdict"] != "static" for s in res["states"]) else
                        "The census lists a static state for this scene")
                     + "; the model's balances degenerate at rest (w = 0).")
        else:
            L.append(f"**Where it goes:** on no census state by t = {last['t']:.0f}: mean velocity "
                     f"{last['mean_velocity']:.4g}, slip {last['slip_velocity']:.4g}, dU/dt {_g(last.get('dU_dt'), 3)}.")
        L += ["", "Model against DEM (5-unit block means of both; ke: kinetic energy per unit mass, mean + fluctuation, "
              "(gd)):", "", "| block (t) | DEM mean u | model mean u | DEM ke | model ke |", "|---|---|---|---|---|"]
        bl = res["blocks"]
        picks = [b for b in bl if any(abs(b["t"] - (x + 2.5)) < 2.6 for x in (0, 10, 20, 50, 100, 200, 400, 600, 800, 1000,
                                                                              1200, 1495))]
        seen = set()
        for b in picks:
            key = round(b["t"] / 5)
            if key in seen:
                continue
            seen.add(key)
            a0 = 5.0 * math.floor(b["t"] / 5.0)
            L.append(f"| {a0:g}-{a0 + 5:g} | {b['dem_u']:.4g} | {b['model_u']:.4g} | {b['dem_ke']:.4g} | {b['model_ke']:.4g} |")
        dw = res["dem_window"]
        if dw["model"]:
            L += ["", f"Over the DEM's last window {dw['window'][0]:g}-{dw['window'][1]:g} (DEM verdict "
                  f"{dw['verdict']}): mean velocity DEM {dw['dem']['mean_velocity']:.4g}, model "
                  f"{dw['model']['mean_velocity']:.4g}; H(1e-2) DEM {dw['dem']['height']:.4g}, model "
                  f"{dw['model']['height']:.4g}; slip DEM {dw['dem']['slip_velocity']:.3g} (first layer), model "
                  f"{dw['model']['slip_velocity']:.3g} (u at the wall); ke DEM {dw['dem']['ke_per_sphere']:.4g}, model "
                  f"{dw['model']['kinetic_energy']:.4g}."]
        elif land["fate"] == "rest":
            L += ["", f"Over the DEM's last window {dw['window'][0]:g}-{dw['window'][1]:g} the model has long been at rest."]
        else:
            L += ["", f"The model's run ended ({res['status']}) at t = {last['t']:.0f}, before the DEM's last window."]
        L += ["", "Does it hang on the start and the numerics? Mean velocity at a few times, and where each run ends:", "",
              "| run | " + " | ".join(f"t={t:g}" for t in TABLE_TIMES) + " | end |", "|---" * (len(TABLE_TIMES) + 2) + "|"]
        for v in [res] + var:
            row = [v["label"]] + [(_g(v["at"][f"{t:g}"]["mean_velocity"], 4) if f"{t:g}" in v["at"] else "-")
                                  for t in TABLE_TIMES]
            ld = v["landing"]
            if ld["fate"] == "rest":
                end = f"rest, t = {ld['last']['t']:.0f}"
            elif ld["fate"] == "census state":
                end = f"{ld['verdict']} ({ld['difference']:.0e}), t = {ld['last']['t']:.0f}"
            else:
                end = f"none ({v['status']}), t = {ld['last']['t']:.0f}"
            L.append("| " + " | ".join(row + [end]) + " |")
        L.append("")
    L += ["## Findings", ""]
    L += out["findings"]
    return "\n".join(L) + "\n"


def findings(out: dict) -> list:
    """The conclusions, each from the numbers computed above."""
    F = []
    done = [r for r in out["rates"] if r["relative"] is not None]
    worst = max(abs(r["relative"]) for r in done)
    grids = ", ".join(f"{st} n = {sorted({r['n'] for r in done if r['state'] == st})}" for st in sorted({r["state"] for r in done}))
    F.append(f"* The integration's rates equal the eigenvalues: largest relative difference {worst:.1e} over "
             f"{len(done)} of {len(out['rates'])} runs ({grids}).")
    for f in out["dense_fates"]:
        ld = f["landing"]
        what = (f"the census {ld['verdict']} state (within {LANDED:g} from t = {ld['landed_at']:.0f} on, "
                f"{ld['difference']:.0e} at t = {ld['last']['t']:.0f})" if ld["fate"] == "census state" else
                f"rest (t = {ld['last']['t']:.0f})" if ld["fate"] == "rest" else
                f"no census state by t = {ld['last']['t']:.0f} ({f['status']})")
        F.append(f"* The dense state pushed {'+' if f['sign'] > 0 else '-'}{f['eps']:g} q goes to {what}.")
    for name in DEM_CASES:
        res = out["dem"][name]["main"]
        land = res["landing"]
        blocks = res["blocks"]
        meta_ts = json.loads((HERE / "data" / f"{name}.json").read_text())["timeseries"]
        t_last = float(meta_ts["t"][-1])
        u_last = float(meta_ts["u"][-1])
        model_at = [b for b in blocks if abs(b["t"] - t_last) < 1e-9]
        fates = {v["landing"]["fate"] + (f" {v['landing'].get('verdict')}" if v["landing"]["fate"] == "census state" else "")
                 for v in [res] + out["dem"][name]["variants"]}
        s = f"* {name}: the model's transient: {land['fate']}"
        if land["fate"] == "census state":
            s += f" ({land['verdict']}, within {LANDED:g} from t = {land['landed_at']:.0f} on)"
        elif land["fate"] == "rest":
            s += f" (by t = {land['last']['t']:.0f})"
        s += f"; every variant ends the same way: {'yes' if len(fates) == 1 else 'no: ' + ', '.join(sorted(fates))}. "
        if model_at:
            m_at = f"the model's at that time {model_at[0]['model_u']:.4g}"
        elif land["fate"] == "rest":
            m_at = "the model is at rest long before"
        else:
            m_at = f"the model's run ended at t = {land['last']['t']:.0f}"
        s += f"The DEM's mean velocity at its end (t = {t_last:g}) is {u_last:.4g}; {m_at}."
        acc = res["acceleration_at_dem_end"]
        if acc["model"] is not None:
            s += (f" Over t = {acc['window'][0]:g}-{acc['window'][1]:g} the DEM accelerates at {acc['dem']:.2e} "
                  f"(g d)^1/2 per (d/g)^1/2, the model at {acc['model']:.2e}: "
                  + ("both still accelerating" if acc["model"] > 0 and acc["dem"] > 0 else "not both accelerating") + ".")
        else:
            s += f" Over t = {acc['window'][0]:g}-{acc['window'][1]:g} the DEM accelerates at {acc['dem']:.2e}; the model is at rest."
        F.append(s)
    return F


# ---------------------------------------------------------------------------------------------
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (at most 2 on a shared machine)")
    ap.add_argument("--out", type=Path, default=HERE, help="folder for data/transient.json and figures/ (validation/dem)")
    ap.add_argument("--summary", type=Path, default=ROOT / "validation" / "results" / "transient.md",
                    help="the markdown summary (validation/results/transient.md)")
    ap.add_argument("--text-only", action="store_true",
                    help="redraw the figures and rewrite the summary from OUT/data/transient.json, no runs")
    args = ap.parse_args(argv)
    if not 1 <= args.jobs <= 8:
        raise ValueError(f"--jobs = {args.jobs} is not valid; allowed: 1..8")
    if args.text_only:
        out = json.loads((args.out / "data" / "transient.json").read_text())
        out["findings"] = findings(out)
        write_text(out, args)
        return 0
    start = time.perf_counter()
    tasks = {}
    with ProcessPoolExecutor(max_workers=args.jobs) as ex:
        for name in DEM_CASES:
            tasks[(name, "main")] = ex.submit(dem_task, name, "main", {})
        for sign in (+1, -1):
            tasks[("dense", sign)] = ex.submit(dense_fate_task, sign)
        for name in DEM_CASES:
            for label, ch in VARIANTS.items():
                tasks[(name, label)] = ex.submit(dem_task, name, label, ch)
        for which, n, eps in ((-1, 128, 1e-5), (-1, 128, -1e-5), (-1, 192, 1e-5), (0, 64, 1e-4), (0, 96, 1e-4)):
            tasks[("rate", which, n, eps)] = ex.submit(rates_task, which, n, eps)
        tasks[("stable",)] = ex.submit(stable_task)
        res = {k: f.result() for k, f in tasks.items()}
    out = dict(command="python validation/dem/transient.py", main=MAIN, variants=VARIANTS, t_model=T_MODEL,
               rates=[v for k, v in res.items() if k[0] == "rate"],
               dense_fates=[res[("dense", s)] for s in (+1, -1)], stable=res[("stable",)],
               dem={name: dict(main=res[(name, "main")], variants=[res[(name, lab)] for lab in VARIANTS])
                    for name in DEM_CASES})
    out["findings"] = findings(out)
    out["seconds"] = time.perf_counter() - start
    (args.out / "data").mkdir(parents=True, exist_ok=True)
    (args.out / "figures").mkdir(parents=True, exist_ok=True)
    (args.out / "data" / "transient.json").write_text(json.dumps(_clean(out), indent=1, allow_nan=False) + "\n")
    write_text(out, args)
    print(f"done in {out['seconds']:.0f} s")
    return 0


def _clean(x):
    """JSON-ready: numpy numbers as Python ones, non-finite floats as None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def write_text(out: dict, args):
    """The figures and the markdown summary from the results ``out``."""
    for name in DEM_CASES:
        plot_case(out["dem"][name]["main"], out["dem"][name]["variants"], args.out / "figures" / f"transient_{name}.png")
    plot_dense(out["dense_fates"], args.out / "figures" / "transient_dense_state.png")
    args.summary.parent.mkdir(parents=True, exist_ok=True)
    args.summary.write_text(markdown(out))


if __name__ == "__main__":
    sys.exit(main())
