"""Read the committed DEM chute-flow profiles (numpy only; LAMMPS is not needed).

>>> from validation.dem.dem_data import CASES, load_case      # doctest: +SKIP
>>> case = load_case("fig10_scene_m6.216")                    # doctest: +SKIP
>>> case["eta"], case["nu"], case["u"], case["w"], case["meta"]["verdict"]  # doctest: +SKIP

Each case has ``data/NAME.csv`` (the profile binned in height, columns ``COLUMNS``) and
``data/NAME.json`` (metadata: parameters, particle count, box, holdup, verdict and its
evidence, steady window, key numbers, LAMMPS version, command). See README.md.
"""
from __future__ import annotations

import math
import csv
import json
import re
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parent / "data"

#: profile columns of every CSV
COLUMNS = ["eta", "nu", "nu_se", "u", "u_se", "T", "T_se", "k", "k_se", "w", "w_se",
           "n_centres", "n_centres_se"]

#: the committed cases (one CSV + one JSON each) that are not sweeps: figures 9-10's scene on rods and
#: on figure 1's sphere lattice, Walton's flat wall (the lattice runs are listed when present)
CASES = [
    "fig9_scene_m2.461",
    "fig10_scene_m6.216",
    "walton_fig6",
]

#: the bumpy-base inclination sweeps (case names bumpy_mu{mu}_a{alpha})
SWEEPS: dict[str, list[str]] = {}

#: the runs that repeat a scene with one thing changed: stiffness (_kn), time step (_dt), seed (_seed),
#: box (_box), or the start (_from_<model state>); their scene is :func:`scene_of`
VARIANTS: list[str] = []

#: the data files that are not runs (the comparison's own tables)
NOT_CASES = ("comparison", "mappings")
_SWEEP = re.compile(r"^(bumpy_mu[0-9.]+)_a([0-9.]+)$")
_VARIANT = re.compile(r"_(kn[0-9.]+|dt[0-9.]+|seed[0-9]+|box[0-9]+|from_[a-z_]+)")


def scene_of(name: str) -> str:
    """The scene a run belongs to: its name without the variant suffixes (stiffness, time step, seed,
    box, start); runs of one scene are replicas of one physical case, not independent scenes."""
    return _VARIANT.split(name)[0] if _VARIANT.search(name) else name


#: what a run leaves at the reference: the stiffness and time step of cases.py, seed 1996, one box, from rest
REFERENCE_VARIANT = {"kn": 1.0, "dt": 1.0, "seed": 1996, "box": 1, "start": "rest"}


def variant_of(name: str) -> dict:
    """What a run changes against its scene's reference run: {"kn": factor, "dt": factor, "seed": n,
    "box": factor, "start": label}, with the defaults for what it leaves alone."""
    out = dict(REFERENCE_VARIANT)
    for m in _VARIANT.finditer(name):
        tag = m.group(1)
        if tag.startswith("kn"):
            out["kn"] = float(tag[2:])
        elif tag.startswith("dt"):
            out["dt"] = float(tag[2:])
        elif tag.startswith("seed"):
            out["seed"] = int(tag[4:])
        elif tag.startswith("box"):
            out["box"] = int(tag[3:])
        else:
            out["start"] = tag[len("from_"):]
    return out


def _discover() -> None:
    """Fill the case lists from the files present."""
    if not DATA.is_dir():
        return
    for p in sorted(DATA.glob("*.json")):
        name = p.stem
        if name in NOT_CASES or not (DATA / f"{name}.csv").exists():
            continue                             # restitution.json, sweeps.json, comparison.json, ...
        m = _SWEEP.match(name)
        if m:
            SWEEPS.setdefault(m.group(1), []).append(name)
        elif scene_of(name) != name:
            VARIANTS.append(name)
        elif name not in CASES:
            CASES.append(name)
    for fam in SWEEPS:
        SWEEPS[fam].sort(key=lambda n: float(_SWEEP.match(n).group(2)))


_discover()

#: every committed case: the named cases, the sweeps, then the variants
ALL_CASES: list[str] = list(CASES) + [n for fam in SWEEPS.values() for n in fam] + VARIANTS


def load_case(name: str) -> dict:
    """Metadata and profile arrays of one committed case.

    Parameters
    ----------
    name : str
        A case name (``ALL_CASES``).

    Returns
    -------
    dict
        ``meta`` (the JSON as a dict) and one numpy array per CSV column (``eta``, ``nu``,
        ``nu_se``, ``u``, ``u_se``, ``T``, ``T_se``, ``k``, ``k_se``, ``w``, ``w_se``,
        ``n_centres``, ``n_centres_se``); NaN where a bin holds no sphere centre.
    """
    meta = json.loads((DATA / f"{name}.json").read_text())
    with open(DATA / f"{name}.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    if header != COLUMNS:
        raise ValueError(f"{name}.csv: columns {header} != {COLUMNS}")
    arr = np.array(body, dtype=float).reshape(-1, len(COLUMNS))
    out = {col: arr[:, i] for i, col in enumerate(COLUMNS)}
    out["meta"] = meta
    return out


def drift_per_100tau(meta: dict) -> dict:
    """How much a run still drifts over its profile window, per 100 time units.

    A straight line is fitted to the 5-time-unit means of the time series (``meta["timeseries"]``)
    inside ``meta["profile_window"]``; its slope times 100 is the drift per 100 time units, given
    for the mean velocity (absolute, and relative to its window mean), the kinetic energy per sphere
    (relative) and, where the series has it, H(1e-2) (relative). ``window`` is the window's length:
    a drift measured over a short window is a weak statement.
    """
    ts = meta["timeseries"]
    w0, w1 = meta["profile_window"]
    out = {"window": float(w1 - w0)}

    def slope(t, y):
        t, y = np.asarray(t, float), np.asarray(y, float)
        m = (t >= w0 - 1e-9) & (t <= w1 + 1e-9) & np.isfinite(y)
        if m.sum() < 3:
            return math.nan, math.nan
        a = np.polyfit(t[m], y[m], 1)[0]
        return float(100.0 * a), float(np.mean(y[m]))

    du, mu = slope(ts["t"], ts["u"])
    dk, mk = slope(ts["t"], ts["ke"])
    out["u"] = du
    out["u_rel"] = du / abs(mu) if mu else math.nan
    out["ke_rel"] = dk / abs(mk) if mk else math.nan
    if "H" in ts:
        dh, mh = slope(ts["H_t"], [math.nan if h is None else h for h in ts["H"]])
        out["H_rel"] = dh / abs(mh) if mh else math.nan
    return out


def clean_json(v):
    """NaN and infinity as None, tuples as lists: what a JSON document holds (so that a text made from the
    document in memory is the text made from the file)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: clean_json(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [clean_json(x) for x in v]
    return v
