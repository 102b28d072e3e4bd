"""Case definitions for the DEM chute flows (importable without LAMMPS).

Units are those of the paper's non-dimensional equations: lengths in flow-sphere
diameters d, velocities in (g d)^(1/2), times in (d/g)^(1/2), and the mass of one flow
sphere m = 1 (density 6/pi). Contact stiffnesses are in m g / d.

A case is a dict of parameters; :func:`make_case` returns a copy with the inclination
and the stiffness factor applied and the run name that encodes them.
"""
from __future__ import annotations

import math

#: particle volume of a flow sphere (d = 1)
V_SPHERE = math.pi / 6.0

#: reference normal stiffness (m g / d) and the time step that goes with it
KN_REF = 1.0e5
DT_REF = 2.5e-4

#: wall-sphere diameter sigma = 2 d and gap s = 0.414 sigma of figures 9-10
_SIGMA_FIG9 = 2.0
_PITCH_FIG9 = _SIGMA_FIG9 * (1.0 + 0.414)

BASE_CASES: dict[str, dict] = {
    # figures 9-10's scene: frictionless spheres on rods of diameter 2d along y
    "fig9_scene_m2.461": dict(
        wall="rods", alpha_deg=20.7, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0,
        d_hat=0.5, s_hat=0.414, holdup_target=2.461, n_flow=600,
        n_rods=4, lx=4 * _PITCH_FIG9, t_max=1500.0, window=100.0),
    "fig10_scene_m6.216": dict(
        wall="rods", alpha_deg=20.7, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0,
        d_hat=0.5, s_hat=0.414, holdup_target=6.216, n_flow=1500,
        n_rods=4, lx=4 * _PITCH_FIG9, t_max=800.0, window=100.0),
    # figures 9-10's scene on figure 1's wall in three dimensions: a square lattice of frozen spheres of
    # diameter sigma = 2 d, pitch sigma (1 + s_hat) in x and y, on a flat plane at their centre height
    # (so a flow sphere that falls into a hole between four wall spheres rests on the plane, its top
    # level with the wall tops: nothing sinks below the gap level). 4 x 4 wall spheres; the box is
    # 4 pitches square, so the holdup is the nearest the particle count gives.
    "fig9_lattice_m2.461": dict(
        wall="lattice", alpha_deg=20.7, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0,
        d_hat=0.5, s_hat=0.414, holdup_target=2.461, n_flow=None,
        lx=4 * _PITCH_FIG9, ly=4 * _PITCH_FIG9, t_max=800.0, window=100.0),
    "fig10_lattice_m6.216": dict(
        wall="lattice", alpha_deg=20.7, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0,
        d_hat=0.5, s_hat=0.414, holdup_target=6.216, n_flow=None,
        lx=4 * _PITCH_FIG9, ly=4 * _PITCH_FIG9, t_max=800.0, window=100.0),
    # Walton (1992), figure 6: flat frictional wall
    "walton_fig6": dict(
        wall="flat", alpha_deg=17.0, r=0.85, r_w=0.85, mu=0.4, mu_w=0.4,
        d_hat=None, s_hat=None, holdup_target=5.75, n_flow=1100,
        lx=None, t_max=800.0, window=100.0),
    # bumpy base of frozen, randomly placed spheres of diameter d
    "bumpy_mu0": dict(
        wall="random", alpha_deg=None, r=0.9, r_w=0.9, mu=0.0, mu_w=0.0,
        d_hat=1.0, s_hat=None, holdup_target=9.0, n_flow=1400,
        lx=None, t_max=600.0, window=100.0),
    "bumpy_mu0.1": dict(
        wall="random", alpha_deg=None, r=0.9, r_w=0.9, mu=0.1, mu_w=0.1,
        d_hat=1.0, s_hat=None, holdup_target=9.0, n_flow=1400,
        lx=None, t_max=600.0, window=100.0),
}


def holdup(n_flow: int, lx: float, ly: float) -> float:
    """Holdup m = N (pi d^3/6) / (Lx Ly d): flow-sphere volume per unit bed area."""
    return n_flow * V_SPHERE / (lx * ly)


def _fmt(x: float) -> str:
    return f"{x:g}"


def make_case(base: str, alpha_deg: float | None = None, kn_factor: float = 1.0,
              seed: int = 1996, u0: float = 0.0, dt_factor: float = 1.0, box_factor: int = 1,
              start: str | None = None) -> dict:
    """Return the full parameter set of one run.

    Parameters
    ----------
    base : str
        A key of :data:`BASE_CASES`.
    alpha_deg : float, optional
        Inclination in degrees; required where the base case leaves it open.
    kn_factor : float
        Multiplies the reference stiffness ``KN_REF``; the time step scales as
        ``kn_factor**-0.5`` so that the steps per contact stay the same.
    seed : int
        Seed of the random base and the initial positions and velocities.
    u0 : float
        Initial mean down-slope velocity of the flow spheres, (g d)^1/2 (a start from a
        moving state, to probe hysteresis); 0 starts from a loose agitated packing at rest.
    dt_factor : float
        Multiplies the time step at fixed stiffness (the time-step check).
    box_factor : int
        Multiplies the box length in x and the particle count (the same holdup on a box twice
        as long: the box-size check).
    start : str, optional
        Label of a model state the run starts from (its nu and velocity profiles, see
        ``run_case.py --start``); None starts from rest.

    Returns
    -------
    dict
        Parameters including ``name``, ``lx``, ``ly``, ``kn``, ``kt``, ``dt`` and the exact
        ``holdup`` from the particle count.
    """
    if base not in BASE_CASES:
        raise KeyError(f"unknown case {base!r}; known: {', '.join(BASE_CASES)}")
    c = dict(BASE_CASES[base])
    c["base"] = base
    name = base
    if alpha_deg is not None:
        if c["alpha_deg"] is not None and alpha_deg != c["alpha_deg"]:
            name += f"_a{_fmt(alpha_deg)}"
        elif c["alpha_deg"] is None:
            name += f"_a{_fmt(alpha_deg)}"
        c["alpha_deg"] = float(alpha_deg)
    if c["alpha_deg"] is None:
        raise ValueError(f"case {base!r} needs --alpha")
    # the suffixes dem_data.variant_of reads back, in this order
    for changed, tag in ((kn_factor != 1.0, f"_kn{_fmt(kn_factor)}"), (dt_factor != 1.0, f"_dt{_fmt(dt_factor)}"),
                         (bool(u0), f"_u{_fmt(u0)}"), (seed != 1996, f"_seed{seed}"),
                         (box_factor != 1, f"_box{box_factor}"), (bool(start), f"_from_{start}")):
        if changed:
            name += tag
    c["name"] = name
    c["u0"] = float(u0)
    c["start"] = start or "rest"
    c["kn_factor"] = kn_factor
    c["dt_factor"] = dt_factor
    c["box_factor"] = int(box_factor)
    c["kn"] = KN_REF * kn_factor
    c["kt"] = 2.0 / 7.0 * c["kn"]
    c["dt"] = DT_REF / math.sqrt(kn_factor) * dt_factor
    c["seed"] = seed
    if c.get("ly") is not None:
        # a lattice wall fixes both box lengths (whole pitches): the particle count is the nearest to
        # the target holdup
        c["lx"] *= box_factor
        c["n_flow"] = int(round(c["holdup_target"] * c["lx"] * c["ly"] / V_SPHERE))
    else:
        # box: Lx given (rods) or square; Ly chosen so the holdup is the target
        area = c["n_flow"] * V_SPHERE / c["holdup_target"]
        if c["lx"] is None:
            c["lx"] = math.sqrt(area)
        c["ly"] = area / c["lx"]
        c["lx"] *= box_factor
        c["n_flow"] *= box_factor
        if c["wall"] == "rods":
            c["n_rods"] *= box_factor
    c["holdup"] = holdup(c["n_flow"], c["lx"], c["ly"])
    return c
