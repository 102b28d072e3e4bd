"""Every state of one of the paper's cases under one reading, and what is measured on each.

A *case* is one distinct parameter set of the paper (several built-in scenes can share one:
figures 11, 12 and 13 plot the same flows).  :func:`solve_case` finds its converged states
and records, for each, its class, its scalars, its shape numbers
(:mod:`bvp_chute.reproduce.metrics`) and its profiles; for each *flowing* state it also
measures

* the spread with the surface nu: H(1e-3), H(1e-4) of the same state (holdup given), or
  the state re-solved with H(1e-4) = caption H (height given): the change of its holdup
  and the largest change of u, nu, w over [0, 0.9 H] (u and w relative to their maxima;
  the top tenth is left out because there the two states differ by construction);
* the closure robustness: the state re-solved, at its holdup, with the Carnahan-Starling and
  the Lun-Savage chi (``CLOSURE_SENSITIVE`` = 10 % change of H(1e-2) or slip, or no flowing
  state there, marks it closure-sensitive);
* the erratum choices: each open switch of the reading flipped alone, at the same holdup;
* the trends: continuation one step either side in each parameter of ``TREND_STEPS``, at
  fixed H(1e-2) (as the paper's figures compare their curves) and at fixed holdup (the
  same material).

How the states are found: the census (:func:`bvp_chute.solve.census.census`), at the holdup
(figures 4, 5, 9, 10: holdup = stated mean nu x H/d) or at the height, every state polished by
collocation.  A case without a state says what the census showed (its certificate, and where
flowing states do exist in the holdups searched).

Results are plain records (:class:`StateRecord`, :class:`CaseResult`), JSON-ready, cached
on disk by a key of the scene's parameters, the reading, the generated code's input hashes
and ``CACHE_VERSION``.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import _generated as gen
from ..io.results import jsonable
from ..model import ModelOptions, Scene
from ..model.scene import scene_numbers
from ..solve import SolverOptions, solve, solve_for_height
from ..solve.continuation import warm_solve
from ..solve.energy import existence_bound
from ..solve.problem import Problem
from ..solve.solution import FLOW_FIELDS, NODE_FIELDS, ByNu, FlowScalars, nu_key
from ..solve.census import CLASSES, census
from ..studies.multiplicity import find_all
from ..studies.stability import solution_stability
from ..studies.warned import recording
from .metrics import shape_metrics

PRESETS = ("derived", "printed", "printed_wall", "paper_fit")
#: Bump when what a CaseResult holds changes (invalidates the cache).
CACHE_VERSION = 14
#: The report's verdicts must not depend on the machine's load: no wall-clock budgets here
#: (the node cap of cold starts, SolverOptions.start_max_nodes, stays: it does not depend on load).
OPTIONS = SolverOptions(attempt_seconds=1e6, time_budget=1e6)
PROFILE_FIELDS = NODE_FIELDS
#: A flowing state whose H(1e-2) or slip moves by more than this under another chi is closure-sensitive.
CLOSURE_SENSITIVE = 0.10
OTHER_CLOSURES = ("carnahan_starling", "lun_savage")
#: Continuation steps of the trends, at fixed H(1e-2): parameter -> (scene fields, step, kind).
#: "abs" steps add, "rel" multiply by (1 +- step); "mu" moves mu and mu_w together.
TREND_STEPS = {
    "alpha_deg": (("alpha_deg",), 0.25, "abs"),
    "height": (("height",), 0.05, "rel"),
    "mu": (("mu", "mu_w"), 0.002, "abs"),
    "r": (("r",), 0.005, "abs"),
    "s_hat": (("s_hat",), 0.05, "abs"),
    "d_hat": (("d_hat",), 0.05, "rel"),
}
#: Same state (deduplication of the height-given search): holdup and slip agree to this.
SAME_RTOL = 1e-4


def set_key(scene: Scene) -> tuple:
    """The numbers that define a parameter set (distinct sets are solved once): the scene's numbers."""
    return tuple(scene_numbers(scene).values())


@dataclass(frozen=True)
class StateRecord(FlowScalars):
    """One converged state of a case under a reading: the numbers of
    :class:`~bvp_chute.solve.solution.FlowScalars` (``holdup``, ``slip_velocity``, ``height``,
    ``mean_nu``, ...; ``height[1e-2]`` and ``height["0.01"]`` are the same) and what the
    reproduction measures on it.

    Attributes
    ----------
    verdict : {"flowing", "near_packed", "plug", "nonphysical", "static"}
        "static": a frozen column the census found and collocation converges to as a static bed
        too (:func:`static_record`); it has the census's scalars, no shape numbers and no profile.
    reasons : list of str
        Why a rejected state was rejected (empty for a flow).
    guess : str
        The start that reached it.
    metrics : dict
        :func:`bvp_chute.reproduce.metrics.shape_metrics`.
    profile : dict of list
        ``PROFILE_FIELDS`` on [0, H(1e-4)] (241 points to H(1e-2), 60 above).
    spread, closures, errata, trends : dict
        Filled for flowing states (module docstring); empty otherwise.
    near_packed : dict
        The share of the holdup within 1 %, 0.1 % and 0.01 % of nu_m, keyed "0.01", "0.001",
        "0.0001" (:data:`bvp_chute.solve.admissibility.NEAR_PACKED_GAPS`).
    stability : dict
        Its linear stability (``Stability.summary()`` of :mod:`bvp_chute.studies.stability`, on the light
        grids): growth_rate, unstable_eigenvalues, stable, ...; empty for a static record.
    """

    verdict: str
    reasons: list
    guess: str
    metrics: dict
    profile: dict = field(repr=False)
    spread: dict = field(default_factory=dict, repr=False)
    closures: dict = field(default_factory=dict, repr=False)
    errata: dict = field(default_factory=dict, repr=False)
    trends: dict = field(default_factory=dict, repr=False)
    near_packed: dict = field(default_factory=dict)
    stability: dict = field(default_factory=dict)

    @property
    def flowing(self) -> bool:
        return self.verdict == "flowing"

    @property
    def closure_sensitive(self) -> bool | None:
        """True when another chi moves H(1e-2) or slip by more than CLOSURE_SENSITIVE (None: not checked)."""
        if not self.closures:
            return None
        return any(c["sensitive"] for c in self.closures.values())

    def to_json(self) -> dict:
        """JSON-ready: the fields, heights and means keyed by :func:`~bvp_chute.solve.solution.nu_key`
        (``StateRecord(**d)`` reads it back)."""
        return {f.name: ({nu_key(k): v for k, v in getattr(self, f.name).items()} if isinstance(getattr(self, f.name), ByNu)
                         else getattr(self, f.name)) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class CaseResult:
    """The states of one case (a distinct parameter set) under one reading.

    Attributes
    ----------
    scene : str
        The first built-in scene of the set; ``same_as`` the others.
    reading : str
    mode : {"holdup", "height"}
    states : list of StateRecord
        Sorted by H(1e-2).
    bound : dict
        The existence bound (:func:`bvp_chute.solve.existence_bound`): case, statement, min_holdup.
    note : str
        With no state: what the census showed (its verdict in words, with the certificate); with
        states: the census states collocation did not confirm, if any.
    seconds : float
    warnings : dict
        The Python warnings the case's solves raised, "Category: message" -> count
        (:mod:`bvp_chute.studies.warned`): recorded, not shown.
    """

    scene: str
    same_as: list
    reading: str
    mode: str
    states: list
    bound: dict
    note: str
    seconds: float
    warnings: dict = field(default_factory=dict)

    @property
    def flowing(self) -> list:
        return [s for s in self.states if s.flowing]

    @property
    def verdict(self) -> str:
        """"flowing" if any state flows, else the first class of CLASSES (near_packed, plug, nonphysical,
        static) that a state has, else "nothing"."""
        for v in CLASSES:
            if any(s.verdict == v for s in self.states):
                return v
        return "nothing"

    def to_json(self) -> dict:
        return {**{f.name: getattr(self, f.name) for f in dataclasses.fields(self)},
                "states": [s.to_json() for s in self.states]}

    @classmethod
    def from_json(cls, d: dict) -> "CaseResult":
        d = dict(d)
        d["states"] = [StateRecord(**s) for s in d["states"]]
        return cls(**d)


# -- helpers -----------------------------------------------------------------------------
def _f(v) -> float:
    v = float(v)
    return v if math.isfinite(v) else math.nan


def _profile(sol) -> dict:
    st = sol.state if sol.state is not None else sol.candidate
    top = float(sol.eta[-1])
    H2 = st.height[1e-2]
    H4 = st.height[1e-4]
    H2 = H2 if math.isfinite(H2) else top
    H4 = min(H4 if math.isfinite(H4) else top, top)
    eta = np.concatenate([np.linspace(0.0, min(H2, top), 241), np.linspace(min(H2, top), max(H4, H2), 61)[1:]])
    eta = np.clip(eta, 0.0, top)
    f = sol(eta)
    return {k: [float(x) for x in np.asarray(f[k] if k != "eta" else eta)] for k in PROFILE_FIELDS}


def _rel(a, b):
    return (a - b) / abs(b) if (math.isfinite(a) and math.isfinite(b) and b != 0) else math.nan


def numbers(st) -> dict:
    """The flow scalars of a state (:data:`~bvp_chute.solve.solution.FLOW_FIELDS`), JSON-ready: non-finite
    numbers NaN, heights and means keyed by :func:`~bvp_chute.solve.solution.nu_key`."""
    out = {}
    for name in FLOW_FIELDS:
        v = getattr(st, name)
        out[name] = v if isinstance(v, str) else {nu_key(k): _f(x) for k, x in v.items()} if isinstance(v, Mapping) \
            else _f(v)
    return out


def record(sol) -> StateRecord:
    """A StateRecord of a converged Solution (flowing or not), without the extras."""
    st = sol.state if sol.state is not None else sol.candidate
    adm = sol.admissibility
    return StateRecord(**numbers(st), verdict=sol.verdict, reasons=list(adm.reasons) if adm else [],
                       guess=sol.guess, metrics=shape_metrics(sol), profile=_profile(sol),
                       near_packed={} if adm is None or not adm.near_packed_shares else
                       {nu_key(k): _f(v) for k, v in adm.near_packed_shares.items()})


def static_record(st) -> StateRecord:
    """A StateRecord of a census state classed static whose collocation polish converged to a
    static bed as well (status ``static_bed``): the census's scalars, no profile."""
    return StateRecord(**numbers(st), verdict="static", reasons=[*st.reasons, "collocation converges to a static bed too"],
                       guess=f"census w_top={st.w_top:.10g}", metrics={}, profile={},
                       near_packed={nu_key(k): _f(v) for k, v in st.near_packed_shares.items()})


def _at_holdup(scene: Scene, holdup: float) -> Scene:
    return scene.with_(height=None, holdup=float(holdup))


# -- finding the states ------------------------------------------------------------------
def find_states(scene: Scene, opt: SolverOptions) -> tuple[list, list, str]:
    """(converged Solutions, static StateRecords, note): every steady state of ``scene``, from the
    census (:mod:`bvp_chute.solve.census`), each polished by collocation; the static columns that
    collocation confirms as static beds are records of their own (:func:`static_record`).  The
    note is the census's verdict when no state converged, or names the states that did not."""
    c = census(scene, solver=opt)
    sols = [st.solution for st in c.states if st.solution is not None and st.solution.status == "converged"]
    statics = [static_record(st) for st in c.states if st.confirmed_static]
    if sols or statics:
        left = [st for st in c.states if not st.confirmed_static and not (st.solution is not None
                                                                   and st.solution.status == "converged")]
        return sols, statics, "; ".join(f"unconfirmed census state w_top={st.w_top:.6g}: {st.flag}" for st in left)
    return [], [], census_verdict(c)


def census_verdict(c) -> str:
    """The census's verdict in words when it found no state: the certificate, and (for a height) the
    range of H(surface_nu) the flowing states of the holdups searched span."""
    if c.states:
        return (f"the census found {len(c.states)} state(s), but none is confirmed by collocation: "
                + "; ".join(f"{st.verdict}: {st.flag}" for st in c.states))
    where = f"holdup {c.holdups[0]:g}" if c.height is None else f"H({c.surface_nu:g}) = {c.height:g}"
    text = f"no steady state at {where} (census: {c.certificate})"
    cu = c.curve
    if c.height is not None and len(cu.get("holdup", ())):
        flow = (cu["class"] == "flowing") & np.isfinite(cu["height"])
        lo, hi = c.holdups
        if flow.any():
            text = (f"no steady state at {where}; flowing states exist only for H(1e-2) "
                    f"{cu['height'][flow].min():.4g}-{cu['height'][flow].max():.4g} (holdups "
                    f"{cu['holdup'][flow].min():.4g}-{cu['holdup'][flow].max():.4g} of the {lo:.3g}-{hi:.3g} searched); "
                    f"census: {c.certificate}")
        else:
            text = f"no steady state at {where}; no flowing state for any holdup {lo:.3g}-{hi:.3g} (census: {c.certificate})"
    return text


def short_verdict(note: str) -> str:
    """The census's verdict in words without its certificate (the part before "(census:" or
    "; census:"): what a table cell or a figure's note line shows."""
    return note.split(" (census:")[0].split("; census:")[0] if note else "no steady state"


# -- the extras of a flowing state -------------------------------------------------------
def _spread(sol, scene: Scene, opt) -> dict:
    st = sol.state
    d = {"height": {nu_key(k): _f(v) for k, v in st.height.items()}}
    if scene.height is None:
        return d
    s4 = solve_for_height(scene.with_(surface_nu=1e-4), opt, guess=sol)
    d["surface_1e-4"] = {"status": s4.status, "verdict": s4.verdict}
    if s4.status == "converged":
        H = float(scene.height)
        eta = np.linspace(0.0, min(0.9 * H, sol.eta[-1], s4.eta[-1]), 401)
        a, b = sol(eta), s4(eta)
        d["surface_1e-4"].update(
            holdup=_f(s4.holdup), holdup_change=_rel(s4.holdup, sol.holdup),
            max_du=float(np.max(np.abs(a["u"] - b["u"])) / np.max(np.abs(a["u"]))),
            max_dnu=float(np.max(np.abs(a["nu"] - b["nu"]))),
            max_dw=float(np.max(np.abs(a["w"] - b["w"])) / np.max(a["w"])))
    return d


def _nearest_flowing(sc: Scene, opt, H_ref: float):
    sols = [s for s in find_all(sc, opt) if s.success]
    if not sols:
        return None
    return min(sols, key=lambda s: abs(s.state.height[1e-2] - H_ref))


def _compare(sol, other, how: str) -> dict:
    if other is None or other.status != "converged":
        return {"how": how, "status": "none" if other is None else other.status, "verdict": None,
                "height": math.nan, "slip_velocity": math.nan, "dheight": math.nan, "dslip_velocity": math.nan,
                "sensitive": True}
    st = other.state if other.state is not None else other.candidate
    dH = _rel(st.height[1e-2], sol.state.height[1e-2])
    ds = _rel(st.slip_velocity, sol.state.slip_velocity)
    return {"how": how, "status": other.status, "verdict": other.verdict, "height": _f(st.height[1e-2]),
            "slip_velocity": _f(st.slip_velocity), "dheight": _f(dH), "dslip_velocity": _f(ds),
            "sensitive": bool(other.verdict != "flowing" or not (abs(dH) <= CLOSURE_SENSITIVE
                                                                  and abs(ds) <= CLOSURE_SENSITIVE))}


def _closures(sol, scene: Scene, opt) -> dict:
    out = {}
    base = _at_holdup(scene, sol.holdup)
    for chi in OTHER_CLOSURES:
        sc = base.with_(model=dataclasses.replace(scene.model, radial_distribution=chi))
        s = solve(sc, opt, guess=sol)
        how = "warm start at the same holdup"
        if not s.success:
            s2 = _nearest_flowing(sc, opt, sol.state.height[1e-2])
            if s2 is not None:
                s, how = s2, "multiplicity search at the same holdup (warm start did not flow)"
        out[chi] = _compare(sol, s, how)
    return out


def erratum_flips(model: ModelOptions, mu_w: float) -> list:
    """(switch, value) for each single flip of the reading's open switches (wall friction only if mu_w > 0)."""
    values = {"b_reading": tuple(gen.B_READINGS), "b_length": gen.B_LENGTHS, "g2_prefactor": gen.G2_PREFACTORS,
              "wall_friction": tuple(gen.WALL_FRICTION)}
    flips = []
    for sw, vals in values.items():
        if sw == "wall_friction" and mu_w == 0:
            continue
        flips += [(sw, v) for v in vals if v != model.switches[sw]]
    return flips


def _errata(sol, scene: Scene, opt) -> dict:
    out = {}
    base = _at_holdup(scene, sol.holdup)
    for sw, v in erratum_flips(scene.model, scene.mu_w):
        ov = dict(scene.model.overrides)
        ov[sw] = v
        m = ModelOptions(reading=scene.model.reading, radial_distribution=scene.model.radial_distribution,
                         concentration_gradient_flux=scene.model.concentration_gradient_flux,
                         overrides=tuple(ov.items()))
        sc = base.with_(model=m)
        s = solve(sc, opt, guess=sol)
        how = "warm start at the same holdup"
        if s.status not in ("converged", "static_bed"):
            # the warm start failed (a converged state that does not flow, or a static bed, is an answer:
            # the flip changes the class): the flowing state nearest in H, as the closures' comparison takes it
            s2 = _nearest_flowing(sc, opt, sol.state.height[1e-2])
            if s2 is not None:
                s, how = s2, "multiplicity search at the same holdup (the warm start did not converge)"
        out[f"{sw}={v}"] = _compare(sol, s, how)
    return out


def trend_values(param: str, scene: Scene) -> list:
    """The parameter values (each a dict of scene fields) one step either side of ``scene``'s."""
    names, step, kind = TREND_STEPS[param]
    v0 = float(getattr(scene, names[0]))
    vals = []
    for sgn in (-1.0, 1.0):
        v = v0 + sgn * step if kind == "abs" else v0 * (1 + sgn * step)
        changes = {n: v for n in names}
        try:
            scene.with_(**changes)
        except ValueError:
            continue
        if param == "mu" and v < 0 or param == "r" and v > 1:
            continue
        vals.append(changes)
    return vals


#: The fixed-holdup path of a trend step is cut into at most this many pieces.
MAX_PIECES = 16


def walk(sol, scene_m: Scene, changes: dict, opt: SolverOptions):
    """``sol``'s branch at ``scene_m`` (a holdup scene) with ``changes``: warm starts in steps,
    halved on failure down to 1/MAX_PIECES of the way.  The flowing Solution, or None."""
    v0 = {k: float(getattr(scene_m, k)) for k in changes}
    cur, t, dt = sol, 0.0, 1.0
    while t < 1.0:
        t1 = min(1.0, t + dt)
        sc = scene_m.with_(**{k: v0[k] + t1 * (changes[k] - v0[k]) for k in changes})
        nxt = warm_solve(cur, sc, opt)
        if nxt.success:
            cur, t = nxt, t1
        else:
            dt /= 2
            if dt < 1.0 / MAX_PIECES:
                return None
    return cur


def step_to(sol, scene_h: Scene, changes: dict, opt: SolverOptions, at_holdup=None, walked=False):
    """The state of ``sol``'s branch at ``scene_h`` with ``changes``, at H(1e-2) = scene_h.height.

    First the height target straight from ``sol``; if that does not reach a flowing state,
    from the state at ``sol``'s holdup with the changes (``at_holdup``, or :func:`walk` unless
    ``walked`` says it was tried).
    """
    target = scene_h.with_(**changes)
    s = solve_for_height(target, opt, guess=sol)
    if s.success:
        return s
    cur = at_holdup
    if cur is None and not walked:
        cur = walk(sol, _at_holdup(scene_h, sol.holdup), changes, opt)
    if cur is None:
        return s
    s2 = solve_for_height(target, opt, guess=cur)
    return s2 if s2.success else s


def _point(value, s):
    if s is not None and s.status == "converged" and s.verdict == "flowing":
        return {"value": float(value), "verdict": "flowing", "metrics": shape_metrics(s)}
    return {"value": float(value), "verdict": "none" if s is None else (s.verdict or s.status), "metrics": {}}


def _trends(sol, scene: Scene, opt) -> dict:
    """{"fixed_H": {param: points}, "fixed_holdup": {param: points}}; at fixed holdup the
    "height" trend varies the holdup by the same relative step."""
    H = sol.state.height[1e-2]
    sh = scene.with_(holdup=None, height=float(H), surface_nu=1e-2)
    sm = _at_holdup(scene, sol.holdup)
    base = shape_metrics(sol)
    fixed_H, fixed_m = {}, {}
    for param, (names, _, _) in TREND_STEPS.items():
        ph = [{"value": float(getattr(sh, names[0])), "verdict": "flowing", "metrics": base}]
        pm = [{"value": float(sol.holdup if param == "height" else getattr(sm, names[0])), "verdict": "flowing",
               "metrics": base}]
        for changes in trend_values(param, sh):
            v = float(changes[names[0]])
            if param == "height":
                cm = {"holdup": sol.holdup * v / H}
                at_m = walk(sol, sm, cm, opt)
                pm.append(_point(cm["holdup"], at_m))
                ph.append(_point(v, solve_for_height(sh.with_(**changes), opt, guess=sol)))
                continue
            at_m = walk(sol, sm, changes, opt)
            pm.append(_point(v, at_m))
            ph.append(_point(v, step_to(sol, sh, changes, opt, at_holdup=at_m, walked=True)))
        fixed_H[param] = sorted(ph, key=lambda p: p["value"])
        fixed_m[param] = sorted(pm, key=lambda p: p["value"])
    return {"fixed_H": fixed_H, "fixed_holdup": fixed_m}


def _extras(sol, scene: Scene, opt, trends=True):
    return dict(spread=_spread(sol, scene, opt), closures=_closures(sol, scene, opt),
                errata=_errata(sol, scene, opt), trends=_trends(sol, scene, opt) if trends else {})


# -- the cache ---------------------------------------------------------------------------
_PKG = Path(__file__).resolve().parents[1]
#: The model and solver code a CaseResult depends on: a change to any of it invalidates the
#: cache (a change to what a CaseResult records is marked by bumping CACHE_VERSION).
CODE_PARTS = ("_generated", "model", "solve", "studies/multiplicity.py", "studies/stability.py")


@functools.lru_cache(maxsize=1)
def code_hash() -> str:
    """sha256 of the source files of ``CODE_PARTS`` (read once per process)."""
    h = hashlib.sha256()
    for part in CODE_PARTS:
        p = _PKG / part
        for f in sorted(p.rglob("*.py")) if p.is_dir() else [p]:
            h.update(f.read_bytes())
    return h.hexdigest()


def cache_key(scene: Scene, reading: str, trends: bool, extras: bool = True) -> str:
    d = {"set": list(set_key(scene)), "reading": reading, "version": CACHE_VERSION, "trends": trends,
         "code": code_hash(), "closure": scene.model.radial_distribution}
    if not extras:
        d["extras"] = False
    payload = json.dumps(d, sort_keys=True, default=str)
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def solve_case(scene: Scene, reading: str, same_as=(), opt: SolverOptions | None = None,
               cache_dir: Path | None = None, trends: bool = True, extras: bool = True) -> CaseResult:
    """Every state of ``scene``'s parameter set under ``reading`` (module docstring), cached.

    ``extras`` False skips the spread, closure, erratum and trend checks of the flowing
    states (the states and their shape numbers only: the quick checks of the test suite);
    ``trends`` False skips the trends alone.
    """
    if reading not in PRESETS:
        raise ValueError(f"reading = {reading!r} is not valid; allowed: {', '.join(PRESETS)}")
    opt = opt or OPTIONS
    sc = scene.with_(model=ModelOptions.preset(reading))
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"{scene.name}-{reading}-{cache_key(sc, reading, trends, extras)}.json"
        if path.exists():
            return CaseResult.from_json(json.loads(path.read_text()))
    t0 = time.perf_counter()
    with recording() as raised:
        sols, statics, note = find_states(sc, opt)
        recs = []
        for s in sols:
            r = dataclasses.replace(record(s), stability=solution_stability(s).summary())
            if s.success and extras:
                r = dataclasses.replace(r, **_extras(s, sc, opt, trends))
            recs.append(r)
        recs = sorted(recs + statics, key=lambda r: r.height[1e-2] if math.isfinite(r.height[1e-2]) else math.inf)
        b = existence_bound(Problem.from_scene(sc if sc.holdup is not None else _at_holdup(sc, 0.3 * sc.height)))
    res = CaseResult(scene=scene.name, same_as=list(same_as), reading=reading,
                     mode="holdup" if sc.holdup is not None else "height", states=recs,
                     bound={"case": b.case, "statement": b.statement, "min_holdup": _f(b.min_holdup),
                            "ratio_range": list(b.ratio_range), "wall_supply_range": list(b.wall_supply_range)},
                     note=note, seconds=time.perf_counter() - t0, warnings=dict(sorted(raised.items())))
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(res.to_json(), default=jsonable))
    return res


__all__ = ["CLOSURE_SENSITIVE", "CaseResult", "PRESETS", "StateRecord", "TREND_STEPS", "code_hash",
           "erratum_flips", "find_states", "record", "set_key", "short_verdict", "static_record", "solve_case", "trend_values"]
