"""Writing results: profile.csv and summary.json per solve, a sweep's and a branch's CSV, a
cross-check's JSON.  Pictures are :mod:`bvp_chute.io.plots`.

The column and key names here are the command line's contract (README, tests): add, never
rename.  Every summary records what ran: the reading, the model, the scene, the options.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..model.scene import scene_numbers
from ..solve.solution import NODE_FIELDS, Solution
from . import runlog
from .saved import value_folder, value_texts

#: profile.csv's columns: the Solution's node fields.
PROFILE_COLUMNS = NODE_FIELDS
#: Leading columns of a sweep's CSV; the summary scalars follow (dicts flattened as
#: ``height_0.001``), then how each value was reached.
SWEEP_LEAD = ("param", "value")


def write_profile_csv(sol: Solution, path: Path) -> Path:
    """One row per node of a converged state (flowing or not); only the header for a failure."""
    data = np.column_stack([getattr(sol, c) for c in PROFILE_COLUMNS]) if sol.status == "converged" else \
        np.empty((0, len(PROFILE_COLUMNS)))
    with runlog.creating(path) as p:
        np.savetxt(p, data, delimiter=",", header=",".join(PROFILE_COLUMNS), comments="", fmt="%.12e")
    return p


def run_record(scene, solver_options=None, source="Scene", method="collocation") -> dict:
    """What a summary records of the input that ran: source, method, model (reading and
    resolved switches), the wall model, the scene's parameters (the wall's among them) and the
    solver options."""
    from .runlog import provenance
    return {**provenance(), "source": source, "method": method, "model": scene.model.record(),
            "wall": scene.wall, "scene_parameters": scene_numbers(scene),
            "solver_options": asdict(solver_options) if solver_options is not None else None}


def summary_dict(sol: Solution, extra: dict | None = None) -> dict:
    """``sol.summary()`` with the scene's name and ``extra`` (e.g. ``run_record``)."""
    d = sol.summary()
    d["scene"] = sol.scene.name
    if extra:
        d.update(extra)
    return d


def write_summary_json(sol: Solution, path: Path, extra: dict | None = None) -> Path:
    return runlog.write_text(path, json.dumps(summary_dict(sol, extra), indent=2, default=jsonable) + "\n")


def write_solution(sol: Solution, out_dir, extra=None, picture=True, state: int | None = None) -> list[Path]:
    """profile.csv, summary.json and (``picture``, a converged state) profile.png into ``out_dir``.

    ``state`` (``solve --all``) numbers the state in the picture's title and the summary.
    When this state has no picture and ``out_dir`` holds a profile.png: outside a command run
    (the Python API) it is removed, so no picture stands beside a failure; in a run it is
    left alone, since the run already removed its previous run's unchanged picture and
    anything else there is not chute's (:mod:`bvp_chute.io.runlog`).
    """
    from .plots import plot_profiles
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if state is not None:
        extra = {**(extra or {}), "state": state}
    paths = [write_profile_csv(sol, out / "profile.csv"), write_summary_json(sol, out / "summary.json", extra)]
    png = out / "profile.png"
    if picture and sol.status == "converged":
        paths.append(plot_profiles([sol], png, states=[state]))
    elif png.exists() and runlog.active() is None:
        png.unlink()
    return paths


def save_solution(sol: Solution, out_dir) -> list[Path]:
    """What ``chute solve`` writes for ``sol`` into ``out_dir``: profile.csv, summary.json (with the
    run record of its scene; the solver options are not part of a Solution) and, for a converged
    state, profile.png; returns the paths.  Also ``bvp_chute.save_solution``."""
    return write_solution(sol, out_dir, extra=run_record(sol.scene, None, source="save_solution"))


#: Leading columns of ``states.csv`` (``solve --all``); the state's scalars follow.
STATES_LEAD = ("state", "class", "regime", "guess", "status", "success", "reading")


def write_states_csv(sols, path: Path) -> Path:
    """One row per state of ``solve --all``: its number, class, regime, start, the reading (its
    label, as summary.json's ``reading``), then the scalars of the state itself (flowing or not;
    ``height_0.01`` etc.)."""
    rows = []
    for k, s in enumerate(sols, 1):
        st = s.state.summary() if s.state is not None else {}
        rows.append({"state": k, "class": s.verdict, "regime": st.get("regime", ""), "guess": s.guess,
                     "status": s.status, "success": s.success, "reading": s.scene.model.label,
                     **_flat({k_: v for k_, v in st.items() if k_ not in ("regime", "reading")})})
    return _write_rows(rows, STATES_LEAD, path)


def _write_rows(rows, lead, path: Path) -> Path:
    """A CSV of dict rows: the ``lead`` columns first, then the others in order of appearance."""
    cols = list(lead)
    for r in rows:
        cols += [k for k in r if k not in cols]
    with runlog.creating(path) as p, open(p, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r.get(k)) for k in cols})
    return p


def _flat(summary: dict) -> dict:
    out = {}
    for k, v in summary.items():
        if isinstance(v, dict):
            out.update({f"{k}_{kk}": vv for kk, vv in v.items()})
        else:
            out[k] = v
    return out


def _cell(v):
    if isinstance(v, float) and not math.isfinite(v):
        return ""
    if isinstance(v, (list, tuple)):
        return "; ".join(map(str, v))
    return "" if v is None else v


def sweep_row(param: str, value, sol, reached: str = "", folder: str = "") -> dict:
    """One row of ``sweep.csv``: ``param, value``, the summary scalars (with ``reading`` and
    ``admissibility``), ``reached`` and ``folder``, the value's folder (:func:`value_folder`)."""
    summary = {k: v for k, v in sol.summary().items() if k != "census"}
    return {"param": param, "value": float(value), **_flat(summary), "reached": reached, "folder": folder}


def write_sweep_rows(rows, path: Path) -> Path:
    """Write rows of :func:`sweep_row` (columns: ``SWEEP_LEAD`` first, then in order of appearance)."""
    return _write_rows(rows, SWEEP_LEAD, path)


def write_sweep_csv(param: str, values, sols, path: Path, how=None) -> Path:
    """One row per value (:func:`sweep_row`), each naming its folder (:func:`value_folder`)."""
    texts = value_texts(values)
    return write_sweep_rows([sweep_row(param, v, s, how[i] if how else "", value_folder(param, texts[i]))
                             for i, (v, s) in enumerate(zip(values, sols))], path)


def write_branch_csv(branch, path: Path) -> Path:
    """One row per branch point: the parameter, the state's scalars, H, mean nu, fold flag, class."""
    with runlog.creating(path) as p, open(p, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(branch.header)
        for row in branch.table():
            w.writerow([v if isinstance(v, str) else ("" if not math.isfinite(v) else f"{v:.12g}") for v in row])
    return p


def write_branch_json(branch, path: Path, scene: str = "", reading: str = "", start=None, extra=None) -> Path:
    """branch.json: what branch.csv does not say (the scene, the reading, the folds located
    between the points, why each direction stopped), for ``chute plot`` and for a reader."""
    rec = {"scene": scene, "reading": reading, "param": branch.param, "folds": branch.folds,
           "stop_reason": branch.stop_reason, "points": len(branch.points), "wall_time_s": branch.wall_time_s}
    if start is not None:
        rec["start"] = {"value": float(getattr(start.scene, branch.param)), "class": start.verdict,
                        "regime": start.state.regime if start.state is not None else None, "guess": start.guess}
    rec.update(extra or {})
    return runlog.write_text(path, json.dumps(rec, indent=2, default=jsonable) + "\n")


def jsonable(v):
    """``json.dumps(default=...)`` for numpy numbers and arrays (anything else as its text)."""
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return str(v)



def write_crosscheck(res: dict, out_dir, title="") -> list[Path]:
    """crosscheck.json (the result without the live objects) and, when both converged, crosscheck.png."""
    from .plots import plot_crosscheck
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    paths = [runlog.write_text(d / "crosscheck.json", json.dumps(
        {k: v for k, v in res.items() if not k.startswith("_")}, indent=2, default=jsonable) + "\n")]
    paper, sol = res["_paper"], res["_collocation"]
    png = d / "crosscheck.png"
    if paper.success and sol.success:
        paths.append(plot_crosscheck(paper, sol, png, title=title))
    elif png.exists() and runlog.active() is None:     # as in write_solution
        png.unlink()
    return paths
