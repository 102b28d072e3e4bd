"""The model side of the DEM comparison that every script here shares: the readings compared, the wall
mappings, the definitions of the compared numbers and how a DEM case becomes a model scene.

``compare.py`` (the comparison, its tables and figures) and ``mappings.py`` (the study over wall mappings
and angles) both import from here, neither from the other.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bvp_chute import ModelOptions, Scene  # noqa: E402
from bvp_chute.solve.admissibility import CLASSES  # noqa: E402

#: the readings of the comparison (the DEM runs were compared before the fully printed reading existed)
READINGS = ("derived", "printed_wall", "paper_fit")
#: the flat wall of Walton's case as the paper models it (figure 6 caption and §6)
FLAT_WALL = {"s_hat": 0.0, "d_hat": 10.0}
#: the DEM numbers compared (DEM JSON key -> comparison name); each is measured on the model
#: state with the DEM's definition (state_numbers)
QUANTITIES = ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "mean_nu", "H", "flow_rate")
STATE_CLASSES = tuple(CLASSES) + ("static",)
ROW_CLASSES = STATE_CLASSES + ("none",)

WALL_MAPPING = {
    "rods": ("d_hat = d/sigma = 0.5 (rods of diameter sigma = 2 d) and s_hat = s/sigma = 0.414 "
             "(gaps s = 0.414 sigma), as the case states them; r_w and mu_w = 0 from the case. Not the model's "
             "wall: the rods have figure 1's section in every x-z plane but no roughness across the flow and "
             "nothing trapped, while the model's wall conditions average over a spherical cap of wall-sphere "
             "normals"),
    "lattice": ("d_hat = 0.5 and s_hat = 0.414 as the case states them: a square lattice of sigma = 2 d spheres "
                "with gaps 0.414 sigma in both directions, figure 1's wall in three dimensions (the wall the "
                "model's conditions describe, spheres whose normals cover a cap), on a flat plane at their "
                "centre height; r_w = 0.95, mu_w = 0. What the model leaves out: the flow spheres trapped in "
                "the holes between four wall spheres (counted per run, spheres_below_eta0), which the model's "
                "wall does not have"),
    "flat": ("s_hat = 0, d_hat = 10, as the paper models Walton's flat frictional wall for "
             "figure 6 ('wall particles ten times smaller than the flow particles, tightly "
             "packed'); r_w = 0.85, mu_w = 0.4 from the case"),
    "random": ("d_hat = 1 (base spheres of the flow spheres' size); s_hat = (pi/(4 phi))^1/2 - 1 "
               "from the base's area fraction phi: the gap of the square lattice with the "
               "same number of base spheres per area, so that figure 1's section along the "
               "flow has the DEM base's mean pitch (the hexagonal-lattice gap "
               "(pi/(2 sqrt3 phi))^1/2 - 1 and touching spheres, s_hat = 0, are tried as a "
               "sensitivity); r_w = r and mu_w = mu from "
               "the case (the base spheres are the flow spheres' material)"),
}
ORIGIN = ("eta = 0 at the tops of the wall in both: the DEM's eta is measured from the rod "
          "tops, the flat plane, or the tops of the frozen base spheres; the model's eta = 0 "
          "is its wall (the surface the flow rests on). The model holds the full DEM holdup, "
          "the DEM's holdup_below_eta0 (material in the grooves or pockets) included.")
DEFINITIONS = {
    "slip": "model: u at eta = 0 (the slip (49)); DEM: mean u of the first layer (centres within "
            "1 d above the lowest occupied centre height). The DEM's u(eta = 0) is given too "
            "(dem_u_at_eta0).",
    "surface_velocity": "nu-weighted mean of u over [H - 1, H], H = H(1e-2) (the DEM's 'spheres "
                        "with centres in [H - 1, H]'); the model's u at the top of its domain "
                        "is model_u_top",
    "mean_velocity": "flow rate / holdup (the DEM's centre-of-mass velocity)",
    "bulk_nu": "mean nu over 0.25 H <= eta <= 0.75 H, H = H(1e-2)",
    "mean_nu": "holdup / H(1e-2)",
    "H": "H(nu = 1e-2): the height where nu falls to 1e-2",
    "flow_rate": "int nu u d(eta); DEM: holdup x mean velocity",
    "rel_": "(model - DEM)/|DEM|",
}


# -- scenes ------------------------------------------------------------------------------
def s_hat_random(area_fraction: float, lattice: str = "square") -> float:
    """s_hat of a random base of area fraction phi: the gap of the equal-density lattice."""
    if lattice == "square":
        return math.sqrt(math.pi / (4.0 * area_fraction)) - 1.0
    if lattice == "hexagonal":
        return math.sqrt(math.pi / (2.0 * math.sqrt(3.0) * area_fraction)) - 1.0
    raise ValueError(f"lattice = {lattice!r} is not valid; allowed: square, hexagonal")


def wall_parameters(meta: dict, s_hat=None) -> dict:
    """The model's wall (s_hat, d_hat, r_w, mu_w) for a DEM case's wall (``WALL_MAPPING``)."""
    p = meta["parameters"]
    wall = p["wall"]
    if wall in ("rods", "lattice"):
        out = {"s_hat": float(p["s_hat"]), "d_hat": float(p["d_hat"])}
    elif wall == "flat":
        out = dict(FLAT_WALL)
    elif wall == "random":
        phi = float(meta["base_area_fraction"])
        if s_hat is None:
            s = s_hat_random(phi)
        elif s_hat == "hexagonal":
            s = s_hat_random(phi, "hexagonal")
        else:
            s = float(s_hat)
        out = {"s_hat": s, "d_hat": float(p["d_hat"])}
    else:
        raise ValueError(f"wall = {wall!r} is not valid; allowed: {', '.join(WALL_MAPPING)}")
    out.update(r_w=float(p["r_w"]), mu_w=float(p["mu_w"]))
    return out


def model_scene(meta: dict, alpha_deg=None, s_hat=None, reading: str = "derived") -> Scene:
    """The model scene of a DEM case: its parameters, its particle-count holdup, the mapped wall."""
    p = meta["parameters"]
    w = wall_parameters(meta, s_hat)
    return Scene(alpha_deg=float(p["alpha_deg"] if alpha_deg is None else alpha_deg), r=float(p["r"]),
                 r_w=w["r_w"], mu=float(p["mu"]), mu_w=w["mu_w"], s_hat=w["s_hat"], d_hat=w["d_hat"],
                 holdup=float(meta["holdup"]), model=ModelOptions.preset(reading),
                 name=f"dem_{meta['name']}")


def scene_key(scene: Scene) -> tuple:
    return tuple(round(float(getattr(scene, f)), 12) for f in
                 ("alpha_deg", "r", "r_w", "mu", "mu_w", "s_hat", "d_hat", "holdup"))


# -- numbers on a state ------------------------------------------------------------------
def _grid_mean(eta, f, a, b, n=2001):
    x = np.linspace(a, b, n)
    return float(np.trapezoid(np.interp(x, eta, f), x) / (b - a))


def state_numbers(rec) -> dict:
    """The DEM analysis' numbers measured on one model state (a StateRecord), DEM definitions."""
    pr = rec.profile or {}
    H = rec.height["0.01"]
    out = {"slip": rec.slip_velocity, "u_top": rec.surface_velocity, "flow_rate": rec.flow_rate, "H": H,
           "H_1e-3": rec.height["0.001"], "holdup": rec.holdup, "max_nu": rec.max_nu, "wall_nu": rec.wall_nu,
           "mean_velocity": rec.flow_rate / rec.holdup, "mean_nu": rec.holdup / H if H > 0 else math.nan,
           "bulk_nu": math.nan, "surface_velocity": math.nan}
    if "eta" not in pr:           # a static column: the census's scalars, no profile to measure
        return out
    eta, u, nu = (np.asarray(pr[k], dtype=float) for k in ("eta", "u", "nu"))
    if math.isfinite(H) and H > 1.0 and eta[-1] >= H - 1e-9:
        out["bulk_nu"] = _grid_mean(eta, nu, 0.25 * H, 0.75 * H)
        x = np.linspace(H - 1.0, H, 2001)
        nux = np.interp(x, eta, nu)
        out["surface_velocity"] = float(np.trapezoid(nux * np.interp(x, eta, u), x) / np.trapezoid(nux, x))
    return out


def dem_numbers(meta: dict) -> dict:
    return {"slip": meta["slip_velocity"], "u_at_eta0": meta["u_at_eta0"],
            "surface_velocity": meta["surface_velocity"], "mean_velocity": meta["mean_velocity"],
            "bulk_nu": meta["bulk_nu"], "mean_nu": meta["mean_nu"], "H": meta["H"]["nu=0.01"],
            "H_1e-3": meta["H"]["nu=0.001"], "flow_rate": meta["holdup"] * meta["mean_velocity"],
            "holdup": meta["holdup"]}


#: a flowing state is "dilute" when its largest nu is below this (the dense states of these scenes have
#: max nu 0.4-0.64, the dilute ones 0.08-0.25)
DILUTE_MAX_NU = 0.3


def state_kind(cls: str, max_nu) -> str:
    """A state's class, with flowing split into dense and dilute (DILUTE_MAX_NU)."""
    if cls != "flowing":
        return cls
    return "flowing (dilute)" if max_nu is not None and math.isfinite(max_nu) and max_nu < DILUTE_MAX_NU \
        else "flowing (dense)"


__all__ = ['DEFINITIONS', 'DILUTE_MAX_NU', 'FLAT_WALL', 'ORIGIN', 'QUANTITIES', 'READINGS', 'ROW_CLASSES', 'STATE_CLASSES', 'WALL_MAPPING', 'dem_numbers', 'model_scene', 's_hat_random', 'scene_key', 'state_kind', 'state_numbers', 'wall_parameters']
