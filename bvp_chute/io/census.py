"""What ``chute census`` writes: states.csv (every zero-curve point), summary.json, census.png.

The picture is the solution set of the scene: the slip velocity and H(1e-2) of every steady state
against the holdup, one style per class (flowing, plug, nonphysical, static), folds marked, the
asymptotes where a branch runs to w_top -> 0 or infinity marked, and the requested holdup (or
height) drawn with the states found there.  What it shows is gathered here as plain data
(:func:`picture_data`, no matplotlib); :mod:`bvp_chute.io.census_draw` draws it.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..solve.census import CURVE_COLUMNS
from . import runlog

STATE_COLUMNS = CURVE_COLUMNS + ("reading",)


def _f(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


def write_states_csv(curve: dict, reading: str, path: Path) -> Path:
    """One row per zero-curve point: ``STATE_COLUMNS`` (the curve's number, the point's holdup, w_top,
    numbers, class, regime and the reading)."""
    n = len(curve.get("holdup", ()))
    with runlog.creating(path) as p, open(p, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(STATE_COLUMNS)
        for i in range(n):
            row = []
            for k in CURVE_COLUMNS:
                v = curve[k][i]
                row.append(v if isinstance(v, str) else (f"{float(v):.12g}" if np.isfinite(v) else ""))
            w.writerow(row + [reading])
    return path


def census_record(target, curve_census=None) -> dict:
    """The JSON document of a census: the states at the requested holdup or height (``states``), the
    folds and the ends of ``curve_census`` (the range drawn), the certificates."""
    c = target
    out = {"scene": c.scene.name, "reading": c.scene.model.label,
           "holdup": list(c.holdups) if len(c.holdups) > 1 else c.holdups[0],
           "height": c.height, "surface_nu": c.surface_nu if c.height is not None else None,
           "states": [st.summary() for st in c.states],
           "n_states": len(c.states), "n_flowing": sum(st.flowing for st in c.states),
           "certificate": c.certificate, "w_range": list(c.w_range), "trajectories": c.trajectories,
           "ends": [{"side": e.side, "w_top": e.w, "certified": e.certified, "asymptotes": list(e.asymptotes),
                     "note": e.note} for e in c.ends]}
    rng = curve_census if curve_census is not None else (c if c.curve else None)
    if rng is not None:
        out["range"] = {"holdups": list(rng.holdups), "points": int(len(rng.curve.get("holdup", ()))),
                        "certificate": rng.certificate,
                        "asymptotes": {e.side: list(e.asymptotes) for e in rng.ends}}
        out["folds"] = [{"holdup": f.holdup, "w_top": f.w_top, "accuracy": _f(f.accuracy), "kind": f.kind}
                        for f in rng.folds]
    else:
        out["folds"] = []
    return out


def picture_data(curve_census, target=None) -> dict:
    """What ``census.png`` shows, as plain data (numbers, strings, arrays; no census objects): the zero
    curves of ``curve_census`` with their classes, its folds and asymptotes, and the states of
    ``target`` (the requested holdup or height) if given.  :func:`bvp_chute.io.census_draw.draw`
    draws it, in this process or in a painter process (:mod:`bvp_chute.io.painter`)."""
    cu = curve_census.curve
    sc = curve_census.scene
    data = {"curve": {k: np.asarray(cu[k]) for k in ("curve", "holdup", "class", "slip_velocity", "height")
                      if k in cu},
            "folds": [float(f.holdup) for f in curve_census.folds],
            "ends": [(e.side, [float(a) for a in e.asymptotes]) for e in curve_census.ends],
            "holdups": [float(v) for v in curve_census.holdups], "certificate": curve_census.certificate,
            "scene": sc.name, "reading": sc.model.label, "wall": sc.wall, "target": None}
    if target is not None:
        data["target"] = {"height": target.height, "holdups": [float(v) for v in target.holdups],
                          "surface_nu": target.surface_nu,
                          "states": [{"holdup": float(st.holdup), "slip_velocity": float(st.slip_velocity),
                                      "height": float(st.height[1e-2]), "verdict": st.verdict,
                                      "flowing": bool(st.flowing)} for st in target.states]}
    return data


def census_figure(curve_census, target=None):
    """The solution set drawn (``picture_data`` then :func:`bvp_chute.io.census_draw.draw`): two
    panels, slip velocity and H(1e-2) against the holdup."""
    from .census_draw import draw
    return draw(picture_data(curve_census, target))


__all__ = ["STATE_COLUMNS", "census_figure", "census_record", "picture_data", "write_states_csv"]
