"""Build and run one DEM chute flow with LAMMPS, stopping on a verdict.

Usage::

    python validation/dem/run_case.py CASE [--alpha DEG] [--kn-factor F] [--dt-factor F]
                                      [--box-factor N] [--t-max T] [--accel-after T]
                                      [--continue-for T] [--seed S] [--u0 U]
                                      [--start STATE.json] --out DIR

``CASE`` is a key of ``cases.BASE_CASES``. The run writes into ``DIR``: the input deck
``in.lammps``, the data file ``init.data``, the LAMMPS log, the time series ``ts.dat``
(fix ave/time), the height-binned chunk averages ``chunks.dat`` (fix ave/chunk) and
``run.json`` (parameters, verdict with its evidence, the steady window, wall-clock time).
``analyse.py`` turns ``DIR`` into the committed CSV/JSON.

LAMMPS is taken from the environment: the ``lammps`` Python module of the running
interpreter (``pip install "lammps[mpi]"``). Its library needs the interpreter's ``lib``
folder (which holds the MPI library) on ``LD_LIBRARY_PATH``; when that is missing the
script adds it and restarts itself once. The run is serial (one MPI rank).

Geometry (z normal to the bed, x down-slope, y cross-stream; periodic in x and y, the top
open): gravity g = 1 along (sin alpha, 0, -cos alpha).

* ``rods``: cylinders of diameter sigma = 2 d along y, axes at z = 0, pitch
  sigma (1 + s_hat) in x (``fix wall/gran/region`` on an intersection of cylinder
  exteriors). eta = 0 at the rod tops, z = 1.
* ``flat``: a flat frictional plane at z = 0 (``fix wall/gran``). eta = 0 at the plane.
* ``random``: one layer of frozen spheres of diameter d, centres at z = 0, placed by
  random sequential adsorption to near saturation (so no flow sphere can pass); a safety
  plane at z = -0.5. eta = 0 at the tops of the base spheres, z = 0.5.
* ``lattice``: figure 1's wall in three dimensions: a square lattice of frozen spheres of
  diameter sigma = 2 d, centres at z = 0, pitch sigma (1 + s_hat) in x and y, on a flat
  plane at their centre height z = 0 (``fix wall/gran zplane 0``), so a flow sphere that
  falls into a hole between four wall spheres rests on the plane with its top at the wall
  tops. eta = 0 at the wall tops, z = sigma/2.

A run stops on its first verdict, except that a steady run goes on for ``--continue-for``
time units (300 by default) past the first time the steady test passes; the profile window
is then that whole continuation, and the drift over it is reported per 100 time units.

``--start STATE.json`` starts from a model state instead of rest: a JSON with the model's
``eta`` (measured from the DEM's eta = 0, the wall tops), ``nu``, ``u`` and ``w`` profiles
and a ``label``. The flow spheres are placed in staggered square layers whose heights follow
the model's cumulative holdup (so the layer density follows nu), each with the model's u at
its height and a Maxwellian fluctuation of temperature 2 w^2 / 3.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import BASE_CASES, V_SPHERE, make_case  # noqa: E402
from steady import accelerating_test, final_verdict, steady_test, stopped_test  # noqa: E402

#: time between samples of the time series and of the chunk profiles (d/g)^1/2
TS_EVERY = 0.1
TS_OUT = 0.5
CHUNK_EVERY = 0.05
CHUNK_BLOCK = 5.0
BIN = 0.05
#: height of the chunk range above the wall reference (d)
CHUNK_SPAN = 80.0
#: length of one run segment between verdict checks
SEGMENT = 10.0


def import_lammps():
    """Import the ``lammps`` module, restarting once with the venv's lib folder on
    ``LD_LIBRARY_PATH`` if its MPI library cannot be loaded."""
    try:
        import lammps
        probe = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        probe.close()
        return lammps
    except OSError:
        if os.environ.get("_DEM_REEXEC"):
            raise
        libdir = os.path.join(sys.prefix, "lib")
        env = dict(os.environ, _DEM_REEXEC="1")
        env["LD_LIBRARY_PATH"] = libdir + os.pathsep + env.get("LD_LIBRARY_PATH", "")
        os.execve(sys.executable, [sys.executable] + sys.argv, env)


def wall_reference(c: dict) -> dict:
    """Heights of the wall in z: ``eta0`` is the z of eta = 0; ``zlo`` the box floor."""
    if c["wall"] in ("rods", "lattice"):        # wall bodies of diameter sigma, axes or centres at z = 0
        sigma = 1.0 / c["d_hat"]
        return dict(eta0=sigma / 2.0, wall_centre_z=0.0, zlo=-sigma / 2.0 - 0.5)
    if c["wall"] == "flat":
        return dict(eta0=0.0, wall_centre_z=None, zlo=-1.0)
    return dict(eta0=0.5, wall_centre_z=0.0, zlo=-1.0)


def random_base(lx: float, ly: float, rng: np.random.Generator, attempts: int = 200000):
    """Random sequential adsorption of unit disks (sphere centres at z = 0) in a periodic
    Lx x Ly cell; returns the (n, 2) centres."""
    pts = np.empty((0, 2))
    for _ in range(attempts):
        p = rng.random(2) * (lx, ly)
        if len(pts):
            dx = pts - p
            dx[:, 0] -= lx * np.round(dx[:, 0] / lx)
            dx[:, 1] -= ly * np.round(dx[:, 1] / ly)
            if np.min((dx ** 2).sum(1)) < 1.0:
                continue
        pts = np.vstack([pts, p])
    return pts


def initial_flow(c: dict, z0: float, rng: np.random.Generator):
    """Flow spheres on a loose jittered cubic lattice (spacing >= 1.15 d) from z0 up."""
    a = 1.15
    nx, ny = int(c["lx"] // a), int(c["ly"] // a)
    ax, ay = c["lx"] / nx, c["ly"] / ny
    n = c["n_flow"]
    k = np.arange(n)
    ix, iy, iz = k % nx, (k // nx) % ny, k // (nx * ny)
    x = (ix + 0.5) * ax + rng.uniform(-0.05, 0.05, n)
    y = (iy + 0.5) * ay + rng.uniform(-0.05, 0.05, n)
    z = z0 + iz * a + rng.uniform(-0.05, 0.05, n)
    v = rng.uniform(-0.3, 0.3, (n, 3))
    v[:, 0] += c.get("u0", 0.0)
    return np.column_stack([x % c["lx"], y % c["ly"], z]), v


def lattice_base(c: dict) -> np.ndarray:
    """Centres (x, y) of the square lattice of wall spheres: pitch sigma (1 + s_hat)."""
    pitch = (1.0 / c["d_hat"]) * (1.0 + c["s_hat"])
    nx, ny = int(round(c["lx"] / pitch)), int(round(c["ly"] / pitch))
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.column_stack([(ix.ravel() + 0.5) * pitch, (iy.ravel() + 0.5) * pitch])


def initial_from_model(c: dict, eta0: float, start: dict, rng: np.random.Generator):
    """Flow spheres placed after a model state: staggered square layers (in-plane spacing
    a >= 1.02 d, alternate layers shifted by half a spacing in x and y, so two spheres of
    neighbouring layers are at least d apart when the layers are sqrt(1 - a^2/2) apart)
    whose heights follow the model's cumulative holdup from the wall, each sphere with the
    model's u at its height and Maxwellian fluctuations of variance 2 w^2 / 3 per component."""
    eta = np.asarray(start["eta"], float)
    nu = np.asarray(start["nu"], float)
    u = np.asarray(start["u"], float)
    w = np.asarray(start["w"], float)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (nu[1:] + nu[:-1]) * np.diff(eta))])
    cum *= c["holdup"] / cum[-1]                     # the DEM's exact holdup
    a = 1.02
    nx, ny = int(c["lx"] // a), int(c["ly"] // a)
    ax, ay = c["lx"] / nx, c["ly"] / ny
    per_layer = nx * ny
    dz_min = math.sqrt(max(1.0 - (ax * ax + ay * ay) / 4.0, 0.0)) + 0.02
    n = c["n_flow"]
    xs = []
    layer, z_prev, placed = 0, None, 0
    m_layer = per_layer * V_SPHERE / (c["lx"] * c["ly"])
    while placed < n:
        k = min(per_layer, n - placed)
        m_mid = (placed + 0.5 * k) * V_SPHERE / (c["lx"] * c["ly"])   # holdup below the layer's middle
        z = float(np.interp(m_mid, cum, eta)) + eta0
        z = max(z, eta0 + 0.5 + 0.02) if z_prev is None else max(z, z_prev + dz_min)
        shift = 0.5 * (layer % 2)
        idx = np.arange(per_layer)
        keep = rng.permutation(per_layer)[:k] if k < per_layer else idx
        ix, iy = idx[keep] % nx, idx[keep] // nx
        xs.append(np.column_stack([((ix + 0.5 + shift) * ax) % c["lx"], ((iy + 0.5 + shift) * ay) % c["ly"],
                                   np.full(k, z)]))
        placed += k
        layer += 1
        z_prev = z
    pos = np.vstack(xs)
    h = pos[:, 2] - eta0
    sd = np.sqrt(2.0 / 3.0) * np.interp(h, eta, w)
    v = rng.standard_normal((n, 3)) * sd[:, None]
    v -= v.mean(axis=0)                              # no net fluctuation momentum
    v[:, 0] += np.interp(h, eta, u)
    info = dict(layers=layer, layer_spacing_min=dz_min, layer_holdup=m_layer,
                top_layer_eta=float(h.max()), model_label=start.get("label"),
                model_holdup=float(start.get("holdup", float("nan"))))
    return pos, v, info


def write_data(path: Path, c: dict, ref: dict, rng: np.random.Generator, start: dict | None = None) -> dict:
    """Write the LAMMPS data file (type 1 flow spheres, type 2 frozen base spheres)."""
    if c["wall"] == "random":
        base, d_base = random_base(c["lx"], c["ly"], rng), 1.0
    elif c["wall"] == "lattice":
        base, d_base = lattice_base(c), 1.0 / c["d_hat"]
    else:
        base, d_base = np.empty((0, 2)), 1.0
    z0 = ref["eta0"] + 0.65
    start_info = None
    if start is None:
        xf, vf = initial_flow(c, z0, rng)
    else:
        xf, vf, start_info = initial_from_model(c, ref["eta0"], start, rng)
    zhi = float(xf[:, 2].max() + 2.0)
    rho = 6.0 / math.pi
    lines = ["DEM chute flow (bvp_chute validation/dem)", "",
             f"{len(xf) + len(base)} atoms", "2 atom types", "",
             f"0 {c['lx']:.10f} xlo xhi", f"0 {c['ly']:.10f} ylo yhi",
             f"{ref['zlo']:.6f} {zhi:.6f} zlo zhi", "", "Atoms # sphere", ""]
    # atom ids: the flow spheres 1..len(xf) (type 1), then the frozen base spheres (type 2, at rest)
    atoms = [f"1 1.0 {rho:.10f} {p[0]:.8f} {p[1]:.8f} {p[2]:.8f}" for p in xf]
    atoms += [f"2 {d_base:.10g} {rho:.10f} {p[0]:.8f} {p[1]:.8f} 0.0" for p in base]
    vels = [f"{v[0]:.6f} {v[1]:.6f} {v[2]:.6f} 0 0 0" for v in vf] + ["0 0 0 0 0 0"] * len(base)
    lines += [f"{i} {a}" for i, a in enumerate(atoms, 1)]
    lines += ["", "Velocities", ""]
    lines += [f"{i} {v}" for i, v in enumerate(vels, 1)]
    path.write_text("\n".join(lines) + "\n")
    area_frac = len(base) * math.pi * d_base ** 2 / 4 / (c["lx"] * c["ly"])
    return dict(n_base=int(len(base)), base_diameter=d_base, base_area_fraction=area_frac,
                zhi_initial=zhi, start=start_info)


def contact_model(kn: float, kt: float, e: float, mu: float) -> str:
    """``pair_coeff``/``fix wall/gran`` model words: Hookean normal spring with damping set
    by the restitution coefficient; tangential spring kt with Coulomb limit mu (no
    tangential damping) or no tangential force for mu = 0."""
    tang = (f"tangential linear_history {kt:.6g} 0.0 {mu:.6g}" if mu > 0
            else "tangential linear_nohistory 0.0 0.0")
    return f"hooke {kn:.6g} {e:.6g} {tang} damping coeff_restitution"


def steps(t: float, dt: float) -> int:
    return max(1, int(round(t / dt)))


def write_deck(path: Path, c: dict, ref: dict) -> str:
    """Write the LAMMPS input deck (everything but the ``run`` commands)."""
    dt = c["dt"]
    a = math.radians(c["alpha_deg"])
    z_lo_bins = ref["eta0"] - 1.5
    nts, nce = steps(TS_EVERY, dt), steps(CHUNK_EVERY, dt)
    # output intervals are whole multiples of the sampling intervals (LAMMPS requires it)
    nto = nts * int(round(TS_OUT / TS_EVERY))
    ncb = nce * int(round(CHUNK_BLOCK / CHUNK_EVERY))
    flow = contact_model(c["kn"], c["kt"], c["r"], c["mu"])
    wallm = contact_model(c["kn"], c["kt"], c["r_w"], c["mu_w"])
    d = [
        "# DEM chute flow: generated by validation/dem/run_case.py",
        f"# case {c['name']}",
        "units lj", "atom_style sphere", "dimension 3", "boundary p p fm",
        "newton off", "comm_modify vel yes", "processors * * 1",
        "read_data init.data",
        "group flow type 1", "group base type 2",
        "neighbor 0.2 bin", "neigh_modify delay 0 every 1 check yes exclude type 2 2",
        "pair_style granular",
        f"pair_coeff 1 1 {flow}",
        f"pair_coeff 1 2 {wallm}",
        f"pair_coeff 2 2 {wallm}",
        "fix frz base freeze",
        f"fix grav flow gravity 1.0 vector {math.sin(a):.12f} 0.0 {-math.cos(a):.12f}",
        "fix integ flow nve/sphere",
    ]
    if c["wall"] == "rods":
        sigma = 1.0 / c["d_hat"]
        pitch = sigma * (1.0 + c["s_hat"])
        names = []
        # rods at x = (i + 1/2) pitch, plus one periodic image on either side
        for i in range(-1, c["n_rods"] + 1):
            nm = f"rod{i + 1}"
            names.append(nm)
            d.append(f"region {nm} cylinder y {(i + 0.5) * pitch:.10f} 0.0 {sigma / 2:.10f} "
                     "INF INF side out")
        d.append(f"region rods intersect {len(names)} {' '.join(names)}")
        d.append(f"fix wall flow wall/gran/region granular {wallm} region rods")
    elif c["wall"] in ("flat", "lattice"):
        d.append(f"fix wall flow wall/gran granular {wallm} zplane 0.0 NULL")
    else:
        d.append(f"fix wall flow wall/gran granular {wallm} zplane -0.5 NULL")
    d += [
        f"timestep {dt:.8g}",
        # time series: mean down-slope velocity, ke per sphere, centre of mass height
        "compute keflow flow ke",
        "variable nflow equal count(flow)",
        "variable time equal step*dt",
        "variable umean equal vcm(flow,x)",
        "variable wmean equal vcm(flow,z)",
        "variable keper equal c_keflow/v_nflow",
        "variable zcm equal xcm(flow,z)",
        f"fix ts flow ave/time {nts} {nto // nts} {nto} v_time v_umean v_wmean v_keper v_zcm "
        "file ts.dat",
        # profiles: fine bins of particle centres
        "variable vx2 atom vx*vx", "variable vy2 atom vy*vy", "variable vz2 atom vz*vz",
        "variable vxz atom vx*vz",
        f"compute cbin flow chunk/atom bin/1d z {z_lo_bins:.6f} {BIN} units box "
        f"bound z {z_lo_bins:.6f} {z_lo_bins + CHUNK_SPAN:.6f} discard yes",
        f"fix prof flow ave/chunk {nce} {ncb // nce} {ncb} cbin density/number vx vy vz "
        "v_vx2 v_vy2 v_vz2 v_vxz norm all ave one file chunks.dat format \" %.8g\"",
        f"thermo {steps(10.0, dt)}",
        "thermo_style custom step v_time v_umean v_keper v_zcm cpu",
    ]
    deck = "\n".join(d) + "\n"
    path.write_text(deck)
    return deck


def read_ts(path: Path) -> np.ndarray:
    """Rows (step, time, u, w, ke, zcm) of the time-series file."""
    if not path.exists():
        return np.empty((0, 6))
    rows = [ln.split() for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    return np.array(rows, dtype=float).reshape(-1, 6)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("case", choices=sorted(BASE_CASES))
    p.add_argument("--alpha", type=float, default=None, help="inclination (deg)")
    p.add_argument("--kn-factor", type=float, default=1.0, help="stiffness / 1e5")
    p.add_argument("--dt-factor", type=float, default=1.0, help="time step / the stiffness's own")
    p.add_argument("--box-factor", type=int, default=1, help="box length in x and particle count, times N")
    p.add_argument("--continue-for", type=float, default=300.0,
                   help="time units a steady run goes on past the first steady pass (0: stop there)")
    p.add_argument("--start", type=Path, default=None,
                   help="JSON of a model state to start from (eta, nu, u, w, label); default: rest")
    p.add_argument("--t-max", type=float, default=None, help="override the case's t_max")
    p.add_argument("--seed", type=int, default=1996)
    p.add_argument("--accel-after", type=float, default=200.0,
                   help="earliest time at which the run may stop as accelerating")
    p.add_argument("--u0", type=float, default=0.0,
                   help="initial mean down-slope velocity (start from a moving state)")
    p.add_argument("--out", required=True, type=Path)
    args = p.parse_args(argv)

    lammps = import_lammps()
    start = json.loads(args.start.read_text()) if args.start else None
    c = make_case(args.case, args.alpha, args.kn_factor, args.seed, args.u0, args.dt_factor,
                  args.box_factor, start["label"] if start else None)
    if args.t_max is not None:
        c["t_max"] = args.t_max
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(c["seed"])
    ref = wall_reference(c)
    geo = write_data(out / "init.data", c, ref, rng, start)
    write_deck(out / "in.lammps", c, ref)

    cwd = os.getcwd()
    os.chdir(out)
    t_wall0 = time.time()
    lmp = lammps.lammps(cmdargs=["-log", "log.lammps", "-screen", "none", "-nocite"])
    version = lmp.version()
    lmp.file("in.lammps")
    nseg = steps(SEGMENT, c["dt"])
    verdict, evidence, t_now = "transient", {}, 0.0
    checks = []
    first_steady = None                 # (time, evidence) of the first steady pass
    while t_now < c["t_max"] - 1e-9 or (first_steady and t_now < first_steady[0] + args.continue_for - 1e-9):
        lmp.command(f"run {nseg} post no")
        t_now += nseg * c["dt"]
        ts = read_ts(Path("ts.dat"))
        if len(ts) < 4:
            continue
        t, u, ke = ts[:, 1], ts[:, 2], ts[:, 4]
        st = stopped_test(t, u, ke, t_now)
        sd = steady_test(t, u, ke, t_now, c["window"])
        ac = accelerating_test(t, u, t_now, c["window"], t_min=args.accel_after)
        checks.append(dict(t=t_now, u=float(u[-1]), ke=float(ke[-1]), steady=sd["steady"],
                           stopped=st["stopped"], accelerating=ac["accelerating"],
                           wall_s=time.time() - t_wall0))
        print(f"{c['name']} t={t_now:7.1f} u={u[-1]:8.3f} ke={ke[-1]:9.4f} "
              f"steady={sd['steady']} stop={st['stopped']} acc={ac['accelerating']} "
              f"wall={time.time() - t_wall0:6.0f}s", flush=True)
        if st["stopped"] and t_now > 20:
            verdict, evidence = "stopped", st
            break
        if sd["steady"] and first_steady is None:
            first_steady = (t_now, sd)
        if first_steady is not None:
            if t_now >= first_steady[0] + args.continue_for - 1e-9:
                verdict, evidence = "steady", first_steady[1]
                break
            continue
        if ac["accelerating"]:
            verdict, evidence = "accelerating", ac
            break
    if verdict == "transient":
        ts = read_ts(Path("ts.dat"))
        verdict, evidence = final_verdict(ts[:, 1], ts[:, 2], ts[:, 4], t_now, c["window"])
    if verdict == "steady" and first_steady is not None:
        window = [first_steady[0], t_now] if t_now > first_steady[0] + 1e-9 else [t_now - c["window"], t_now]
    elif verdict == "steady":
        window = [t_now - c["window"], t_now]
    else:
        window = None
    lmp.close()
    os.chdir(cwd)
    run = dict(case=c, wall_reference=ref, geometry=geo, lammps_version=version,
               lammps_version_string="LAMMPS 22 Jul 2025 - Update 4 (pip lammps "
               + _pkg_version() + ")",
               command="python validation/dem/run_case.py " + " ".join(
                   a if a != str(args.out) else "DIR" for a in (argv or sys.argv[1:])),
               verdict=verdict, evidence=evidence, t_end=t_now,
               steady_window=window, first_steady_t=first_steady[0] if first_steady else None,
               continue_for=args.continue_for,
               wall_clock_s=time.time() - t_wall0, mpi_ranks=1, checks=checks,
               sampling=dict(ts_every=TS_EVERY, ts_out=TS_OUT, chunk_every=CHUNK_EVERY,
                             chunk_block=CHUNK_BLOCK, bin=BIN, segment=SEGMENT,
                             chunk_block_actual=steps(CHUNK_EVERY, c["dt"]) * int(round(
                                 CHUNK_BLOCK / CHUNK_EVERY)) * c["dt"]))
    (out / "run.json").write_text(json.dumps(run, indent=1))
    print(f"{c['name']}: {verdict} at t = {t_now:.1f}, wall {run['wall_clock_s']:.0f} s")
    return 0


def _pkg_version() -> str:
    try:
        from importlib.metadata import version
        return version("lammps")
    except Exception:  # pragma: no cover
        return "unknown"


if __name__ == "__main__":
    sys.exit(main())
