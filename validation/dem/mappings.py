"""The model side of the DEM comparison, first: where the model flows for each DEM scene.

    python validation/dem/mappings.py --out validation/dem          # data/mappings.json, data/mappings.csv

For every DEM case (``dem_data.ALL_CASES``) the census (:func:`bvp_chute.solve.census.census`) finds
every steady state at the DEM's holdup (from its particle count)

* over the wall mappings that can be defended for its wall (:data:`MAPPINGS`: s_hat on a grid from
  0 to the geometric value, d_hat from half the geometric value to it), at the DEM's angle, and
* on a 0.5 degree grid of angles around the DEM's angle (:data:`ANGLE_OFFSETS`), at the chosen
  mapping (``model_side.WALL_MAPPING``) and at touching wall spheres (s_hat = 0),

under every reading preset. Each state carries its class (flowing / near_packed / plug /
nonphysical / static), and each polished state the numbers the DEM reports, measured with the DEM's
definitions (``model_side.state_numbers``), with the factor by which it is furthest from the DEM
(``worst_factor`` = exp(max |ln(model/DEM)|) over slip, surface velocity, mean velocity, bulk nu and
H(1e-2)). No clock decides anything here; the census is deterministic.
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

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
for _p in (str(ROOT), str(HERE)):
    if _p not in sys.path:
        sys.path.insert(0, _p)

from bvp_chute.model import READINGS  # noqa: E402
from bvp_chute.reproduce.states import record  # noqa: E402
from bvp_chute.solve.census import census  # noqa: E402
import model_side  # noqa: E402
import dem_data  # noqa: E402

#: angle offsets (degrees) of the grid around each DEM angle
ANGLE_OFFSETS = (-1.0, -0.5, 0.0, 0.5, 1.0)
#: the numbers that say how far a model state is from the DEM
DISTANCE = ("slip", "surface_velocity", "mean_velocity", "bulk_nu", "H")
COLUMNS = (["case", "dem_verdict", "dem_alpha_deg", "alpha_deg", "reading", "mapping", "s_hat", "d_hat", "holdup",
            "state", "model_class", "worst_factor"]
           + [f"{k}_{q}" for q in DISTANCE for k in ("model", "dem")] + ["model_max_nu", "model_flow_rate"])


def mappings(meta: dict) -> list[tuple[str, float, float]]:
    """(label, s_hat, d_hat) of the wall mappings tried for a DEM case's wall.

    * random base (frozen spheres of the flow spheres' size at area fraction phi): s_hat 0, 0.05,
      0.10, 0.15 and the square-lattice value (pi/(4 phi))^1/2 - 1 (0.195 at phi 0.55), with the
      hexagonal-lattice value; d_hat 0.5, 0.75 and the geometric 1;
    * rods and the sphere lattice of figures 9-10 (sigma = 2 d, gaps 0.414 sigma): s_hat 0, 0.1, 0.2,
      0.3 and the geometric 0.414; d_hat 0.25, 0.375 and the geometric 0.5;
    * Walton's flat wall: s_hat 0 with d_hat 5, 10 (the paper's choice) and 20.

    A pair with s_hat > d_hat is left out: the gap would be wider than a flow sphere, which then
    does not rest on the wall spheres (``bvp_chute.model.wall.check_geometry`` refuses it).
    """
    p = meta["parameters"]
    wall = p["wall"]
    if wall == "random":
        phi = float(meta["base_area_fraction"])
        geo = model_side.s_hat_random(phi)
        hexa = model_side.s_hat_random(phi, "hexagonal")
        s_vals = [(f"s_hat={s:g}", s) for s in (0.0, 0.05, 0.10, 0.15)] + [("hexagonal", hexa), ("geometric", geo)]
        d_vals = (0.5, 0.75, 1.0)
    elif wall in ("rods", "lattice"):
        s_vals = [(f"s_hat={s:g}", s) for s in (0.0, 0.1, 0.2, 0.3)] + [("geometric", float(p["s_hat"]))]
        d_vals = (0.25, 0.375, float(p["d_hat"]))
    elif wall == "flat":
        return [(f"flat d_hat={d:g}", 0.0, d) for d in (5.0, 10.0, 20.0)]
    else:
        raise ValueError(f"wall = {wall!r} is not valid; allowed: random, rods, lattice, flat")
    out = []
    for label, s in s_vals:
        for d in d_vals:
            if s > d:                 # the gap wider than a flow sphere: it would not rest on the wall
                continue
            out.append((label if d == d_vals[-1] else f"{label}, d_hat={d:g}", float(s), float(d)))
    return out


def chosen_mappings(meta: dict) -> list[tuple[str, float, float]]:
    """The mappings of the angle grid: the comparison's own (``model_side.wall_parameters``) and s_hat = 0."""
    w = model_side.wall_parameters(meta)
    out = [("chosen", w["s_hat"], w["d_hat"])]
    if w["s_hat"] != 0.0:
        out.append(("s_hat=0", 0.0, w["d_hat"]))
    return out


def _distance(model: dict, dem: dict) -> float:
    logs = []
    for q in DISTANCE:
        a, b = model.get(q), dem.get(q)
        if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)) or a <= 0 or b <= 0:
            return math.nan
        logs.append(abs(math.log(a / b)))
    return math.exp(max(logs))


def states_of(meta: dict, alpha: float, s_hat: float, d_hat: float, reading: str, memo: dict) -> list[dict]:
    """Every census state of the DEM case's scene at (alpha, s_hat, d_hat) under ``reading``."""
    scene = model_side.model_scene(meta, alpha_deg=alpha, reading=reading).with_(s_hat=s_hat, d_hat=d_hat)
    key = (model_side.scene_key(scene), reading)
    if key in memo:
        return memo[key]
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        c = census(scene, holdup=scene.holdup)
    out = []
    for st in c.states:
        sol = st.solution
        numbers = {}
        if sol is not None and sol.status == "converged":
            numbers = model_side.state_numbers(record(sol))
        else:
            numbers = {"slip": st.slip_velocity, "H": st.height[1e-2], "max_nu": st.max_nu,
                       "mean_velocity": st.flow_rate / st.holdup, "flow_rate": st.flow_rate,
                       "surface_velocity": math.nan, "bulk_nu": math.nan}
        out.append({"class": st.verdict, "numbers": {k: numbers.get(k) for k in
                                                     (*DISTANCE, "max_nu", "flow_rate")}})
    memo[key] = out
    return out


def study_case(name: str, memo: dict, readings=tuple(READINGS)) -> dict:
    """The mapping and angle grids of one DEM case (module docstring)."""
    meta = dem_data.load_case(name)["meta"]
    dem = model_side.dem_numbers(meta)
    alpha0 = float(meta["parameters"]["alpha_deg"])
    points = []

    def add(alpha, label, s, d, rd, grid):
        found = states_of(meta, alpha, s, d, rd, memo)
        for i, st in enumerate(found, start=1):
            points.append(dict(grid=grid, alpha_deg=alpha, reading=rd, mapping=label, s_hat=s, d_hat=d, state=i,
                               model_class=st["class"], numbers=st["numbers"],
                               worst_factor=_distance(st["numbers"], dem)))
        if not found:
            points.append(dict(grid=grid, alpha_deg=alpha, reading=rd, mapping=label, s_hat=s, d_hat=d, state=0,
                               model_class="none", numbers={}, worst_factor=math.nan))

    for rd in readings:
        for label, s, d in mappings(meta):
            add(alpha0, label, s, d, rd, "mapping")
        for label, s, d in chosen_mappings(meta):
            for off in ANGLE_OFFSETS:
                add(alpha0 + off, label, s, d, rd, "angle")
    return {"case": name, "dem_verdict": meta["verdict"], "dem_alpha_deg": alpha0, "holdup": meta["holdup"],
            "wall": meta["parameters"]["wall"], "dem": {q: dem[q] for q in DISTANCE}, "points": points}


def summary(c: dict) -> dict:
    """What the study says of one DEM case (an entry of ``run()["cases"]``): the (reading, mapping) pairs
    with a flowing state at the DEM's angle, those with a near-packed one, the closest flowing state
    (overall and per reading), and per reading and angle-grid mapping the angles where the model flows."""
    at = [pt for pt in c["points"] if pt["grid"] == "mapping"]
    flowing = [pt for pt in at if pt["model_class"] == "flowing"]

    def brief(pt):
        return {"reading": pt["reading"], "mapping": pt["mapping"], "s_hat": pt["s_hat"], "d_hat": pt["d_hat"],
                "alpha_deg": pt["alpha_deg"], "class": pt["model_class"],
                "kind": model_side.state_kind(pt["model_class"], pt["numbers"].get("max_nu")),
                "worst_factor": pt["worst_factor"], "numbers": pt["numbers"]}

    def closest(pts):
        pts = [pt for pt in pts if pt["worst_factor"] is not None and math.isfinite(pt["worst_factor"])]
        return brief(min(pts, key=lambda pt: pt["worst_factor"])) if pts else None

    readings = sorted({pt["reading"] for pt in c["points"]})
    angle = {}
    for rd in readings:
        angle[rd] = {}
        for pt in c["points"]:
            if pt["grid"] == "angle" and pt["reading"] == rd:
                lst = angle[rd].setdefault(pt["mapping"], [])
                if pt["model_class"] == "flowing" and pt["alpha_deg"] not in lst:
                    lst.append(pt["alpha_deg"])
        for k in angle[rd]:
            angle[rd][k] = sorted(angle[rd][k])
    return {"n_mappings": len({(pt["mapping"], pt["s_hat"], pt["d_hat"]) for pt in at}),
            "n_censuses": len({(pt["reading"], pt["mapping"], pt["alpha_deg"], pt["grid"]) for pt in c["points"]}),
            "flowing_at_dem_angle": sorted({(pt["reading"], pt["mapping"]) for pt in flowing}),
            "near_packed_at_dem_angle": sorted({(pt["reading"], pt["mapping"]) for pt in at
                                                if pt["model_class"] == "near_packed"}),
            "closest": closest(flowing),
            "closest_per_reading": {rd: closest([pt for pt in flowing if pt["reading"] == rd]) for rd in readings},
            "angle_flowing": angle, "dem": c["dem"]}


def run(cases=None, readings=tuple(READINGS), progress=print) -> dict:
    memo: dict = {}
    out = []
    for name in cases or dem_data.ALL_CASES:
        doc = study_case(name, memo, readings)
        if progress:
            sm = summary(doc)
            progress(f"{name}: {len(sm['flowing_at_dem_angle'])} (reading, mapping) pairs flow at the DEM's angle; "
                     f"closest: {None if sm['closest'] is None else round(sm['closest']['worst_factor'], 3)}")
        out.append(doc)
    return {"command": "python validation/dem/mappings.py --out validation/dem", "readings": list(readings),
            "angle_offsets": list(ANGLE_OFFSETS), "distance": list(DISTANCE),
            "definitions": {"worst_factor": "exp(max |ln(model/DEM)|) over " + ", ".join(DISTANCE)
                            + " (DEM definitions, model_side.DEFINITIONS)"},
            "cases": out}


def rows(doc: dict) -> list[dict]:
    out = []
    for c in doc["cases"]:
        for p in c["points"]:
            r = {"case": c["case"], "dem_verdict": c["dem_verdict"], "dem_alpha_deg": c["dem_alpha_deg"],
                 "alpha_deg": p["alpha_deg"], "reading": p["reading"], "mapping": p["mapping"], "s_hat": p["s_hat"],
                 "d_hat": p["d_hat"], "holdup": c["holdup"], "state": p["state"], "model_class": p["model_class"],
                 "worst_factor": p["worst_factor"], "model_max_nu": p["numbers"].get("max_nu"),
                 "model_flow_rate": p["numbers"].get("flow_rate")}
            for q in DISTANCE:
                r[f"model_{q}"] = p["numbers"].get(q)
                r[f"dem_{q}"] = c["dem"][q]
            out.append(r)
    return out


def write(doc: dict, outdir: Path) -> None:
    data = outdir / "data"
    data.mkdir(parents=True, exist_ok=True)
    (data / "mappings.json").write_text(json.dumps(dem_data.clean_json(doc), indent=1))
    with open(data / "mappings.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows(doc):
            w.writerow({k: ("" if v is None or (isinstance(v, float) and not math.isfinite(v)) else
                            (f"{v:.10g}" if isinstance(v, float) else v)) for k, v in r.items()})


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=HERE)
    p.add_argument("--cases", nargs="*", default=None)
    args = p.parse_args(argv)
    doc = run(args.cases)
    write(doc, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
