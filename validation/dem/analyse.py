"""Turn the raw output of one ``run_case.py`` run into the committed CSV, JSON and PNG.

Usage::

    python validation/dem/analyse.py RAWDIR [RAWDIR ...] [--data validation/dem/data]
                                     [--figures validation/dem/figures]

For each RAWDIR (holding ``run.json``, ``ts.dat``, ``chunks.dat``) it writes
``DATA/NAME.csv`` (profile), ``DATA/NAME.json`` (metadata and key numbers) and
``FIGURES/NAME.png``.

Profiles (conventions in README.md):

* fine bins of particle-centre height (0.05 d) come from ``fix ave/chunk`` in blocks of
  5 time units; pairs of blocks make the analysis blocks of 10 time units;
* nu is the true solid fraction of a horizontal slab: each sphere counted in a fine bin
  contributes its exact volume inside each slab (centre taken at the fine-bin centre), so
  the integral of nu over eta is the holdup of the spheres counted;
* u and T are averages over the spheres whose centres lie in the bin; T is computed in each
  fine bin about that bin's own mean velocity, T = (<C_x^2> + <C_y^2> + <C_z^2>)/3, then
  count-weighted into the coarse bin (no shear smearing across a coarse bin);
* k = 3T/2, w = k^(1/2) (units g d and (g d)^1/2);
* values are window totals; standard errors are the scatter of the analysis-block values
  divided by sqrt(number of blocks).
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import holdup  # noqa: E402
from steady import final_verdict  # noqa: E402
from dem_data import drift_per_100tau  # noqa: E402

HERE = Path(__file__).resolve().parent
COARSE = 0.25          # d, width of the committed bins
BLOCK = 10.0           # time units per analysis block
TRANSIENT_SPAN = 50.0  # profile window of a run that is not steady (its last 50 time units)
STOPPED_SPAN = 20.0    # profile window of a stopped bed (its last 20 time units)
#: the figures draw u and w only in bins holding at least this many centres per sample
PLOT_MIN_CENTRES = 0.05
COLUMNS = ["eta", "nu", "nu_se", "u", "u_se", "T", "T_se", "k", "k_se", "w", "w_se",
           "n_centres", "n_centres_se"]


def read_chunks(path: Path):
    """Blocks of ``fix ave/chunk`` output: (steps, coord, array[block, chunk, 9])."""
    steps, data = [], []
    with open(path) as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    i = 0
    coord = None
    while i < len(lines):
        step, nchunk, _ = lines[i].split()
        nchunk = int(nchunk)
        block = np.loadtxt(lines[i + 1:i + 1 + nchunk], ndmin=2)
        steps.append(int(step))
        if coord is None:
            coord = block[:, 1]
        data.append(block[:, 2:])
        i += 1 + nchunk
    return np.array(steps), coord, np.array(data)


def read_ts(path: Path) -> np.ndarray:
    rows = [ln.split() for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    return np.array(rows, dtype=float)


def slab_nu(ncount_per_area: np.ndarray, zc: np.ndarray, zgrid: np.ndarray,
            width: float) -> np.ndarray:
    """Solid fraction averaged over slabs of ``width`` centred on ``zgrid``, from sphere
    centres (d = 1) at ``zc`` with ``ncount_per_area`` centres per unit bed area: the
    exact volume of each sphere inside each slab, pi * int (1/4 - h^2) dh, over the
    slab width. Summed over the slabs it returns pi/6 per sphere exactly."""
    def F(h):
        h = np.clip(h, -0.5, 0.5)
        return np.pi * (0.25 * h - h ** 3 / 3.0)
    h = zgrid[:, None] - zc[None, :]
    vol = F(h + width / 2) - F(h - width / 2)
    return (vol / width) @ ncount_per_area


def combine(blocks: np.ndarray) -> np.ndarray:
    """Join raw blocks [block, chunk, column] of equal length: counts and densities are
    averaged, the per-sphere averages (velocities and their products) weighted by the
    count of each block."""
    out = blocks.mean(0)
    n = blocks[:, :, 0]
    tot = n.sum(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(tot > 0, n / tot, 0.0)
    out[:, 2:] = np.einsum("bc,bck->ck", w, blocks[:, :, 2:])
    return out


def block_profiles(arr: np.ndarray, coord: np.ndarray, eta0: float, area: float,
                   bin_w: float):
    """Coarse-bin profiles of one analysis block (arr: [chunk, 9] averaged columns).

    Columns of arr: Ncount, density/number, vx, vy, vz, vx2, vy2, vz2, vxz."""
    n = arr[:, 0]
    vx, vy, vz = arr[:, 2], arr[:, 3], arr[:, 4]
    Tf = (arr[:, 5] - vx ** 2 + arr[:, 6] - vy ** 2 + arr[:, 7] - vz ** 2) / 3.0
    # <v^2> - <v>^2 from 8-digit output: clip the round-off below zero (bins seen by a
    # single sphere, T = 0 within 1e-6)
    Tf = np.clip(Tf, 0.0, None)
    eta_f = coord - eta0
    sub = int(round(COARSE / bin_w))
    ncoarse = len(coord) // sub
    m = ncoarse * sub
    nc = n[:m].reshape(ncoarse, sub)
    Nc = nc.sum(1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (nc * vx[:m].reshape(ncoarse, sub)).sum(1) / Nc
        T = (nc * Tf[:m].reshape(ncoarse, sub)).sum(1) / Nc
    # solid fraction: fine grid with the same spacing, averaged over each coarse bin
    zc = eta_f
    nu_f = slab_nu(n / area, zc, zc, bin_w)
    nu = nu_f[:m].reshape(ncoarse, sub).mean(1)
    eta_c = eta_f[:m].reshape(ncoarse, sub).mean(1)
    return dict(eta=eta_c, N=Nc, u=u, T=T, nu=nu, n_fine=n, vx_fine=vx, eta_fine=eta_f)


def crossing(eta: np.ndarray, nu: np.ndarray, level: float):
    """Highest eta above the nu maximum where nu falls to ``level`` (log-linear), or None."""
    i0 = int(np.argmax(nu))
    for i in range(len(nu) - 1, i0, -1):
        if nu[i - 1] >= level > nu[i] or (nu[i - 1] >= level and nu[i] <= 0):
            if nu[i] <= 0:
                return float(eta[i])
            a, b = math.log(nu[i - 1]), math.log(nu[i])
            return float(eta[i - 1] + (math.log(level) - a) / (b - a) * (eta[i] - eta[i - 1]))
    return None


def analyse(raw: Path, data_dir: Path, fig_dir: Path | None) -> dict:
    run = json.loads((raw / "run.json").read_text())
    c = run["case"]
    dt = c["dt"]
    eta0 = run["wall_reference"]["eta0"]
    area = c["lx"] * c["ly"]
    steps, coord, blocks = read_chunks(raw / "chunks.dat")
    t_blk = steps * dt
    ts = read_ts(raw / "ts.dat")
    t, u_t, ke_t = ts[:, 1], ts[:, 2], ts[:, 4]
    verdict = run["verdict"]
    t_end = run["t_end"]
    if verdict == "transient":
        # re-apply the verdict tests of steady.py at the time limit (the same as
        # run_case.py does now), so every committed verdict follows one rule
        verdict, ev = final_verdict(t, u_t, ke_t, t_end, c["window"])
        run["verdict"], run["evidence"] = verdict, ev
        if verdict == "steady":
            run["steady_window"] = [t_end - c["window"], t_end]
    if verdict == "steady":
        w0, w1 = run["steady_window"]
        status = "steady"
    elif verdict == "stopped":
        w0, w1 = max(0.0, t_end - STOPPED_SPAN), t_end
        status = "stopped"
    else:
        w0, w1 = max(0.0, t_end - TRANSIENT_SPAN), t_end
        status = "transient"
    raw_block = run["sampling"].get("chunk_block_actual", run["sampling"]["chunk_block"])
    per = int(round(BLOCK / raw_block))
    tol = 0.02 * raw_block
    # raw blocks lying wholly inside the window (to within 2 % of a block)
    sel = np.where((t_blk - raw_block >= w0 - tol) & (t_blk <= w1 + tol))[0]
    nb = len(sel) // per
    sel = sel[len(sel) - nb * per:]
    groups = sel.reshape(nb, per)
    bin_w = run["sampling"]["bin"]
    prof_blocks = [block_profiles(combine(blocks[g]), coord, eta0, area, bin_w)
                   for g in groups]
    allp = block_profiles(combine(blocks[sel]), coord, eta0, area, bin_w)
    stack = {k: np.array([p[k] for p in prof_blocks]) for k in ("N", "u", "T", "nu")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # bins seen in fewer than 2 blocks
        se = {k: np.nanstd(v, axis=0, ddof=1) / np.sqrt(np.sum(np.isfinite(v), axis=0))
              for k, v in stack.items()}
    eta = allp["eta"]
    keep = np.where((allp["nu"] > 0) | (allp["N"] > 0))[0]
    lo, hi = keep[0], keep[-1] + 1
    k = 1.5 * allp["T"]
    w = np.sqrt(np.clip(k, 0, None))
    k_se = 1.5 * se["T"]
    with np.errstate(invalid="ignore", divide="ignore"):
        w_se = np.where(w > 0, k_se / (2 * w), np.nan)
    prof = dict(eta=eta, nu=allp["nu"], nu_se=se["nu"], u=allp["u"], u_se=se["u"],
                T=allp["T"], T_se=se["T"], k=k, k_se=k_se, w=w, w_se=w_se,
                n_centres=allp["N"], n_centres_se=se["N"])
    prof = {kk: v[lo:hi] for kk, v in prof.items()}
    data_dir.mkdir(parents=True, exist_ok=True)
    name = c["name"]
    with open(data_dir / f"{name}.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(COLUMNS)
        for i in range(len(prof["eta"])):
            wr.writerow([_g(prof[col][i]) for col in COLUMNS])

    # key numbers
    m_count = holdup(c["n_flow"], c["lx"], c["ly"])
    m_prof = float(np.sum(prof["nu"]) * COARSE)
    counted = float(allp["N"].sum())
    H = {f"{lev:g}": crossing(prof["eta"], prof["nu"], lev) for lev in (1e-2, 1e-3, 1e-4)}
    H2 = H["0.01"]
    nfine, vxf, etaf = allp["n_fine"], allp["vx_fine"], allp["eta_fine"]
    occ = np.where(nfine >= 1e-3 * nfine.max())[0]
    z_low = etaf[occ[0]]
    lay = (etaf >= z_low) & (etaf < z_low + 1.0)
    slip = float(np.sum(nfine[lay] * vxf[lay]) / np.sum(nfine[lay]))
    ok = prof["n_centres"] > 0
    u_eta0 = float(np.interp(0.0, prof["eta"][ok], prof["u"][ok])) if prof["eta"][ok][0] <= 0 \
        else float(np.polyval(np.polyfit(prof["eta"][ok][:2], prof["u"][ok][:2], 1), 0.0))
    surf = bulk = mean_nu = None
    if H2 is not None:
        s = (etaf >= H2 - 1.0) & (etaf < H2)
        surf = float(np.sum(nfine[s] * vxf[s]) / np.sum(nfine[s])) if nfine[s].sum() > 0 else None
        b = (prof["eta"] >= 0.25 * H2) & (prof["eta"] <= 0.75 * H2)
        bulk = float(np.mean(prof["nu"][b])) if b.any() else None
        mean_nu = m_count / H2
    win = (t >= w0) & (t <= w1)
    below0 = float(np.sum(prof["nu"][prof["eta"] < 0]) * COARSE)
    # spheres whose centres lie below the wall tops (trapped in grooves or holes), mean per sample
    n_below0 = float(np.sum(nfine[etaf < 0.0]))
    # H(1e-2) of every raw block (5 time units): the height's time series
    H_blocks = []
    for i in range(len(t_blk)):
        bp = block_profiles(blocks[i], coord, eta0, area, bin_w)
        H_blocks.append(crossing(bp["eta"], bp["nu"], 1e-2))
    ts_doc = _downsample(t, u_t, ke_t, 5.0)
    ts_doc["H_t"] = [round(float(x - raw_block / 2), 3) for x in t_blk]
    ts_doc["H"] = [None if h is None else round(float(h), 4) for h in H_blocks]
    variant = dict(start=c.get("start", "rest"), kn_factor=c["kn_factor"], dt_factor=c.get("dt_factor", 1.0),
                   seed=c["seed"], box_factor=c.get("box_factor", 1))
    meta = dict(
        name=name, status=status, verdict=verdict,
        parameters=dict(alpha_deg=c["alpha_deg"], r=c["r"], r_w=c["r_w"], mu=c["mu"],
                        mu_w=c["mu_w"], wall=c["wall"], wall_geometry=_wall_text(c),
                        d_hat=c["d_hat"], s_hat=c["s_hat"], kn=c["kn"], kt=c["kt"],
                        kn_factor=c["kn_factor"], dt=dt,
                        damping="pair_style granular / fix wall/gran: hooke with damping "
                                "coeff_restitution (normal), tangential "
                                + ("linear_history kt, no tangential damping, Coulomb mu"
                                   if c["mu"] > 0 else "none (frictionless)"),
                        e_flow_flow=c["r"], e_flow_wall=c["r_w"],
                        effective_mass_wall=1.0, effective_mass_flow_flow=0.5,
                        contact_time_flow_flow=_tc(c["r"], 0.5, c["kn"]),
                        contact_time_flow_wall=_tc(c["r_w"], 1.0, c["kn"]),
                        seed=c["seed"]),
        n_flow=c["n_flow"], n_base=run["geometry"]["n_base"],
        base_area_fraction=run["geometry"]["base_area_fraction"],
        box=dict(lx=c["lx"], ly=c["ly"], z_wall_reference=eta0,
                 wall_centre_z=run["wall_reference"]["wall_centre_z"]),
        holdup=m_count, holdup_target=c["holdup_target"],
        holdup_from_profile=m_prof, holdup_below_eta0=below0,
        centres_counted_fraction=counted / c["n_flow"],
        spheres_below_eta0=n_below0, variant=variant, initial_state=run["geometry"].get("start"),
        first_steady_t=run.get("first_steady_t"), continue_for=run.get("continue_for"),
        profile_window=[w0, w1], n_blocks=int(nb), block_length=BLOCK,
        steady_window=run["steady_window"], steady_test=run["evidence"] if verdict == "steady"
        else None, verdict_evidence=run["evidence"],
        t_end=t_end, H={"nu=" + kk: v for kk, v in H.items()},
        bulk_nu=bulk, mean_nu=mean_nu,
        mean_velocity=float(np.mean(u_t[win])),
        mean_velocity_se=_block_se(t[win], u_t[win], BLOCK),
        ke_per_sphere=float(np.mean(ke_t[win])),
        slip_velocity=slip, u_at_eta0=u_eta0, surface_velocity=surf,
        definitions=dict(
            eta="height of the bin centre above the wall reference, in d (see box)",
            slip_velocity="mean down-slope velocity of the spheres whose centres lie within "
                          "1 d above the lowest occupied centre height",
            u_at_eta0="centre-binned u profile interpolated (or linearly extrapolated from "
                      "the two lowest bins) at eta = 0",
            surface_velocity="mean velocity of the spheres whose centres lie in "
                             "[H - 1, H] with H = H(nu = 1e-2)",
            bulk_nu="mean of the binned nu over 0.25 H <= eta <= 0.75 H, H = H(nu = 1e-2)",
            mean_nu="holdup / H(nu = 1e-2)",
            mean_velocity="time mean over the profile window of the centre-of-mass "
                          "down-slope velocity of the flow spheres",
            H="highest eta above the nu maximum where the binned nu falls to the level"),
        timeseries=ts_doc,
        wall_clock_s=run["wall_clock_s"], mpi_ranks=run["mpi_ranks"],
        lammps_version=run["lammps_version_string"], command=run["command"],
        analysis_command=f"python validation/dem/analyse.py RAWDIR/{name}",
        columns=COLUMNS, bin_width=COARSE)
    meta["drift_per_100tau"] = drift_per_100tau(meta)
    (data_dir / f"{name}.json").write_text(json.dumps(meta, indent=1) + "\n")
    if fig_dir is not None:
        plot_case(meta, prof, fig_dir / f"{name}.png")
    return meta


def _tc(e: float, m_eff: float, kn: float) -> float:
    ln = math.log(e)
    zeta = -ln / math.sqrt(math.pi ** 2 + ln ** 2)
    return math.pi / (math.sqrt(kn / m_eff) * math.sqrt(1 - zeta ** 2))


def _wall_text(c: dict) -> str:
    if c["wall"] == "rods":
        return (f"cylinders of diameter sigma = {1 / c['d_hat']:g} d along y (cross-stream), "
                f"axes at z = 0, pitch sigma (1 + {c['s_hat']}) in x")
    if c["wall"] == "lattice":
        sigma = 1 / c["d_hat"]
        return (f"square lattice of frozen spheres of diameter sigma = {sigma:g} d, centres at z = 0, pitch "
                f"sigma (1 + {c['s_hat']}) = {sigma * (1 + c['s_hat']):.4g} d in x and y, on a flat plane at "
                "their centre height z = 0 (fix wall/gran zplane 0)")
    if c["wall"] == "flat":
        return "flat frictional plane z = 0 (fix wall/gran zplane)"
    return ("one layer of frozen spheres of diameter d, centres at z = 0, random sequential "
            "adsorption in the x-y plane to near saturation")


def _block_se(t, y, block):
    if len(t) < 2:
        return None
    edges = np.arange(t[0], t[-1] + 1e-9, block)
    means = [y[(t >= a) & (t < a + block)].mean() for a in edges if ((t >= a) & (t < a + block)).sum()]
    if len(means) < 2:
        return None
    return float(np.std(means, ddof=1) / math.sqrt(len(means)))


def _downsample(t, u, ke, every):
    edges = np.arange(0.0, t[-1] + every, every)
    out = dict(t=[], u=[], ke=[], every=every)
    for a in edges:
        m = (t >= a) & (t < a + every)
        if m.any():
            out["t"].append(round(float(t[m].mean()), 3))
            out["u"].append(round(float(u[m].mean()), 5))
            out["ke"].append(round(float(ke[m].mean()), 5))
    return out


def _g(x) -> str:
    x = float(x)
    return "nan" if not np.isfinite(x) else f"{x:.6g}"


def plot_case(meta: dict, prof: dict, path: Path) -> None:
    """u, nu, w against eta with error bars, and the time series with the window."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 5, figsize=(18.5, 4.8))
    eta = prof["eta"]
    ok = prof["n_centres"] >= PLOT_MIN_CENTRES
    for a, key, lab in [(ax[0], "u", "u / (g d)$^{1/2}$"), (ax[1], "nu", r"$\nu$"),
                        (ax[2], "w", "w = (k / g d)$^{1/2}$")]:
        sel = ok if key != "nu" else np.ones_like(ok)
        x, dx = prof[key][sel], np.nan_to_num(prof[key + "_se"][sel])
        a.fill_betweenx(eta[sel], x - 2 * dx, x + 2 * dx, color="tab:blue", alpha=0.3,
                        lw=0, label="$\\pm$ 2 s.e. (block averages)")
        a.plot(x, eta[sel], ".-", ms=2.5, lw=0.8, color="tab:blue")
        a.set_xlabel(lab)
        a.axhline(0.0, color="0.5", lw=0.6, ls="--")
        H = meta["H"]["nu=0.01"]
        if H is not None:
            a.axhline(H, color="tab:red", lw=0.6, ls=":")
        a.grid(alpha=0.3)
    ax[0].set_ylabel(r"$\eta$ = height above the wall reference / d")
    ax[1].set_xlim(0, max(0.7, float(np.nanmax(prof["nu"])) * 1.1))
    ax[0].legend(fontsize=8, loc="upper left")
    ts = meta["timeseries"]
    a = ax[3]
    a.plot(ts["t"], ts["u"], color="tab:blue", label="mean u (left)")
    a.set_ylabel("mean u / (g d)$^{1/2}$", color="tab:blue")
    b = a.twinx()
    b.plot(ts["t"], ts["ke"], color="tab:orange", label="ke per sphere (right)")
    b.set_ylabel("ke per sphere / (m g d)", color="tab:orange")
    a.set_ylim(bottom=0)
    b.set_ylim(bottom=0)
    w0, w1 = meta["profile_window"]
    a.axvspan(w0, w1, color="tab:green" if meta["status"] == "steady" else "tab:red",
              alpha=0.15, label=("steady window" if meta["status"] == "steady"
                                  else f"profile window ({meta['verdict']})"))
    a.set_xlabel(r"t / (d/g)$^{1/2}$")
    h1, l1 = a.get_legend_handles_labels()
    h2, l2 = b.get_legend_handles_labels()
    a.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower right")
    a.grid(alpha=0.3)
    c = ax[4]                                   # the height against time (5-time-unit blocks)
    if "H" in ts:
        hh = np.array([np.nan if h is None else h for h in ts["H"]], float)
        c.plot(ts["H_t"], hh, color="tab:purple", lw=1.0, label=r"H($\nu$ = 1e-2), 5-unit blocks")
        c.axvspan(w0, w1, color="tab:green" if meta["status"] == "steady" else "tab:red", alpha=0.15,
                  label="profile window")
        c.set_ylim(bottom=0)
        c.legend(fontsize=7, loc="lower right")
    else:
        c.text(0.5, 0.5, "no H(t): this run's analysis\npredates the height series", ha="center",
               va="center", transform=c.transAxes, fontsize=9)
    c.set_xlabel(r"t / (d/g)$^{1/2}$")
    c.set_ylabel("H / d")
    c.grid(alpha=0.3)
    p = meta["parameters"]
    ax[2].set_title(f"u, w drawn where a bin holds >= {PLOT_MIN_CENTRES} centres",
                    fontsize=8)
    fig.suptitle(f"{meta['name']}: {meta['verdict']}; alpha = {p['alpha_deg']:g} deg, "
                 f"r = {p['r']:g}, r_w = {p['r_w']:g}, mu = {p['mu']:g}, holdup "
                 f"{meta['holdup']:.3f}, N = {meta['n_flow']}, start {meta.get('variant', {}).get('start', 'rest')} "
                 r"(dashed: eta = 0, dotted: H($\nu$=1e-2))", fontsize=10)
    fig.tight_layout()
    save_small_png(fig, path)
    plt.close(fig)


def save_small_png(fig, path: Path, dpi: int = 80) -> None:
    """Save a figure as a palette PNG (a few tens of kB), so the committed pictures stay
    small."""
    import io

    from PIL import Image
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    buf.seek(0)
    img = Image.open(buf).convert("RGB").quantize(colors=96, method=Image.Quantize.MEDIANCUT)
    img.save(path, optimize=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("raw", nargs="+", type=Path)
    p.add_argument("--data", type=Path, default=HERE / "data")
    p.add_argument("--figures", type=Path, default=HERE / "figures")
    args = p.parse_args(argv)
    for r in args.raw:
        m = analyse(r, args.data, args.figures)
        print(f"{m['name']}: {m['verdict']} holdup {m['holdup']:.4f} (profile "
              f"{m['holdup_from_profile']:.4f}) H(1e-2) {m['H']['nu=0.01']} bulk nu "
              f"{m['bulk_nu']} u_mean {m['mean_velocity']:.3f} slip {m['slip_velocity']:.3f} "
              f"surface {m['surface_velocity']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
