"""The ``chute`` command: argument parsing and printing; the work is the library's.

    chute solve [SCENE] [--out DIR]      profile.csv, summary.json, profile.png
    chute census SCENE [--holdup M|LO:HI | --height H]   every steady state: states.csv, census.png
    chute stability SCENE [--holdup M | --height H]      which of them is stable: summary.json, stability.png
    chute check SCENE                    validate only
    chute sweep SCENE --param NAME --values A:B:N [--out DIR]
    chute branch SCENE --param NAME --range A:B [--out DIR]
    chute crosscheck SCENE [--out DIR]   the paper's §5 scheme beside collocation
    chute plot DIR... [--out FILE]       redraw or overlay saved results, without solving
    chute scenes [NAME]                  list the built-in scenes, or print one as TOML
    chute report [--out DIR]             the symbolic derivation report
    chute reproduce TARGET [--out DIR]   the paper verified figure by figure
    chute bench [--out DIR]              work-precision of every method
    chute extremes [--out DIR]           the robustness grid

Every command takes ``--json`` (one JSON document on stdout) and ``--quiet``; every command
that writes a folder records in ``DIR/run.json`` exactly the files it wrote, with their checksums
(:mod:`bvp_chute.io.runlog`), and first removes those of its previous run there that are
unchanged, nothing else.  ``chute --version`` prints the version and commit.

SCENE is a path to a TOML scene file (:mod:`bvp_chute.io.scenefile`) or a built-in name
(:mod:`bvp_chute.model.scenes`).  Exit codes: 0 a flowing state; 1 no flowing state (the
summary is still written, with the reason); 2 invalid input or usage (one line on stderr a
problem, no traceback, nothing written); 130 interrupted (Ctrl-C: one line, and run.json says
so; with ``--json`` the JSON document too); 141 stdout's reader went away (``chute scenes |
head -2``: quietly).  Input is checked completely before any solve starts; only errors of that
phase become exit 2, so a ValueError from inside a solve (a bug) still shows its traceback.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import textwrap
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from .io.progress import Progress
from .io.saved import BRANCH_COLUMNS, KINDS, folder_kind, value_folder, value_texts
from .io import runlog
from .io.runlog import RUN_FILE, RunFolder, git_commit, package_version
from .io.results import (jsonable, run_record, summary_dict, sweep_row, write_branch_csv, write_branch_json,
                         write_crosscheck, write_solution, write_states_csv, write_sweep_rows)
from .io.scenefile import load, to_toml
from .model import CONTINUABLE, READINGS
from .model.scene import HEIGHT_ONLY, scene_numbers
from .model import scenes
from .solve import FORMULATIONS, GUESS_NAMES, SolverOptions, solve
from .solve.admissibility import CLASSES as ADMISSIBILITY_CLASSES
from .solve.options import ACCURACIES
from .studies.parallel import executor_for, imap
from .studies.sweep import SWEEPABLE, scene_at

MAX_SWEEP_VALUES = 1000


class _Usage(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise _Usage(message)


def _reading_flag(p):
    p.add_argument("--reading", choices=tuple(READINGS), default=None,
                   help="the reading of the printed wall terms (overrides [model] reading; switches set in "
                   "the scene file still override it): derived (default), printed, paper_fit")


def _jobs_flag(p, what):
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help=f"worker processes (default 1): {what}")


def _solver_flags(p):
    _reading_flag(p)
    p.add_argument("--formulation", choices=FORMULATIONS, default=None,
                   help="overrides [solver] formulation (overburden, the default, or height, a cross-check)")
    p.add_argument("--tol", type=float, default=None, help="overrides [solver] tol")
    p.add_argument("--accuracy", choices=tuple(ACCURACIES), default=None,
                   help="a need instead of a tolerance: fast (tol 1e-5), default (1e-8), tight (1e-10); "
                   "README 'Accuracy and cost' shows what each delivers and costs")
    p.add_argument("--no-continuation", action="store_true",
                   help="do not fall back on continuation in holdup when every start fails (faster failures)")


def _stability_flag(p):
    p.add_argument("--no-stability", action="store_true",
                   help="do not compute the linear stability of the states written (growth_rate, "
                   "unstable_eigenvalues, stable: on by default, grids 32/48/64, a fraction of a second per state)")


def _command(sub, name, help, scene=None, out="output folder (default ./out)"):
    """A subcommand with its SCENE argument (help text ``scene``; none if None) and its --out folder."""
    p = sub.add_parser(name, help=help)
    if scene is not None:
        p.add_argument("scene", help=scene)
    if out is not None:
        p.add_argument("--out", default="out", help=out)
    return p


_SCENE = "a scene file or built-in name"


def _version_text() -> str:
    c = git_commit()
    return f"chute (bvp_chute) {package_version()}" + (f", commit {c}" if c else "")


def _parser():
    ap = _Parser(prog="chute", description="Steady granular flow down a bumpy inclined chute "
                 "(Cao, Ahmadi & Massoudi 1996).  SCENE is a .toml scene file or a built-in name "
                 "(`chute scenes`).  Exit codes: 0 a flowing state, 1 no flowing state, 2 invalid input (nothing "
                 "written), 130 interrupted (DIR/run.json says so), 141 stdout closed by its reader.")
    ap.add_argument("--version", action="version", version=_version_text(),
                    help="print the package version and git commit, and exit")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    s = sub.add_parser("solve", help="solve a scene and write profile.csv, summary.json, profile.png")
    s.add_argument("scene", nargs="?", default=scenes.DEFAULT,
                   help=f"a scene file or built-in name (default {scenes.DEFAULT})")
    s.add_argument("--out", default="out", help="output folder (default ./out)")
    s.add_argument("--guess", choices=GUESS_NAMES, default=None,
                   help="use this initial guess only (picks one of several steady states; no continuation); "
                   "for a height scene, the start of the height target")
    s.add_argument("--all", action="store_true",
                   help="search for every distinct steady state from a family of starts and write each "
                   "into DIR/state_K/")
    _jobs_flag(s, "with --all, the starts side by side")
    _stability_flag(s)
    _solver_flags(s)
    ce = _command(sub, "census", "every steady state of a scene, by shooting from the free surface: at a holdup, "
                  "over a range of holdups or at a height; writes states.csv, census.png, summary.json", _SCENE)
    ce.add_argument("--holdup", default=None, metavar="M|LO:HI",
                    help="one holdup M, or a range LO:HI (default: the scene's holdup or height)")
    ce.add_argument("--height", type=float, default=None, metavar="H",
                    help="the states with H(surface_nu) = H (surface_nu: the scene's, default 1e-2)")
    _reading_flag(ce)
    _jobs_flag(ce, "the range drawn and the requested holdup side by side")
    st = _command(sub, "stability", "the linear stability of every steady state of a scene at a holdup or height "
                  "(the census's states, the unsteady balances linearised on Chebyshev grids); writes summary.json, "
                  "stability.png", _SCENE)
    st.add_argument("--holdup", type=float, default=None, metavar="M",
                    help="the holdup (default: the scene's holdup or height)")
    st.add_argument("--height", type=float, default=None, metavar="H",
                    help="the states with H(surface_nu) = H (surface_nu: the scene's, default 1e-2)")
    st.add_argument("--meshes", default=None, metavar="N1,N2,...",
                    help="Chebyshev degrees, increasing (default 96,128,192): the growth rate must agree to "
                    "1e-6 across them")
    _reading_flag(st)
    c = _command(sub, "check", "validate a scene (file or name) without solving", _SCENE, out=None)
    _reading_flag(c)
    w = _command(sub, "sweep", "solve a scene over a range of one parameter, with warm starts", _SCENE)
    w.add_argument("--param", required=True, help=f"one of {', '.join(SWEEPABLE)}")
    w.add_argument("--values", required=True,
                   help="A:B:N (N values from A to B, ends included) or v1,v2,...")
    _jobs_flag(w, "values in N contiguous chunks, each warm-started along itself")
    _solver_flags(w)
    w.add_argument("--pictures", action="store_true",
                   help="also write profile.png for every value (off by default: drawing costs more than "
                   "solving; the overlay profiles.png is always written)")
    w.add_argument("--past-folds", action="store_true",
                   help="where the branch ends (a fold), solve the remaining values from cold starts instead "
                   "of stopping there")
    x = _command(sub, "crosscheck", "run the paper's iterative scheme (§5) and collocation on a scene and "
                 "compare them", _SCENE)
    x.add_argument("--guess", choices=("dilute", "dense"), default="dilute",
                   help="the §5 scheme's initial guess (default dilute)")
    _reading_flag(x)
    b = _command(sub, "branch", "follow the steady branch through a scene in one parameter (pseudo-arclength, "
                 "through folds)", _SCENE + " (a height scene is first solved for its holdup)")
    b.add_argument("--param", required=True, help=f"one of {', '.join(CONTINUABLE)}")
    b.add_argument("--range", required=True, help="A:B, the parameter window")
    b.add_argument("--guess", choices=GUESS_NAMES, default=None,
                   help="start on the steady state this initial guess reaches")
    b.add_argument("--max-points", type=int, default=200, help="points per direction at most (default 200)")
    b.add_argument("--y", default="flow_rate", metavar="QUANTITY",
                   help=f"the quantity branch.png draws against the parameter, beside the slip velocity: one of "
                   f"{', '.join(BRANCH_COLUMNS)} (default flow_rate; mean_nu and height at the surface nu 1e-2)")
    _stability_flag(b)
    _reading_flag(b)
    pl = sub.add_parser("plot", help="redraw or overlay saved results without solving: profile folders (chute "
                        "solve), sweep, branch and solve --all folders")
    pl.add_argument("dirs", nargs="+", metavar="DIR",
                    help="a folder chute wrote: a profile folder (profile.csv + summary.json), a sweep (sweep.csv), "
                    "a branch (branch.csv) or a solve --all folder (states.csv); several DIRs: their profiles "
                    "overlaid in one picture (branch folders cannot be overlaid)")
    pl.add_argument("--out", default=None, metavar="FILE",
                    help="the picture to write, .png, .pdf or .svg (default DIR/replot.png for one DIR, "
                    "./overlay.png for several); only this one file is written, no run.json")
    pl.add_argument("--y", default=None, metavar="QUANTITY",
                    help=f"for a branch folder (only), the quantity drawn against the parameter: one of "
                    f"{', '.join(BRANCH_COLUMNS)} (default flow_rate)")
    sc = sub.add_parser("scenes", help="list the built-in scenes, or print one as a scene file")
    sc.add_argument("name", nargs="?", help="print this built-in scene as TOML")
    _reading_flag(sc)
    bn = _command(sub, "bench", "work-precision: error against cost for collocation (analytic and FD "
                  "Jacobians) and the §5 scheme on the same states; writes workprecision.csv, .png, .md")
    bn.add_argument("--repeats", type=int, default=5, help="interleaved runs per setting (default 5; the median)")
    bn.add_argument("--quick", action="store_true", help="one state (figure 9 dilute), 2 repeats: a smoke run")
    ex = _command(sub, "extremes", "robustness grid: figure 9's scene with one factor at a time taken to its "
                  "extreme, plus corners; writes extremes.csv, .md, .png")
    ex.add_argument("--quick", action="store_true", help="the combined corners only (7 cells)")
    _jobs_flag(ex, "cells solved side by side")
    _command(sub, "report", "write the symbolic derivation report (needs sympy)")
    rp = sub.add_parser("reproduce", help="verify the paper figure by figure: solve every case under each "
                        "reading, draw the figures, check the stated numbers and conclusions; writes DIR/REPORT.md")
    rp.add_argument("target", help="all, a figure (fig3 ... fig19), a group (fig09_10, fig11_13, ...) or lattice "
                    "(every combination of the switches against the stated numbers: DIR/results/lattice.*)")
    rp.add_argument("--out", default="out",
                    help="output folder (default ./out): DIR/REPORT.md, DIR/reproduce/figures, DIR/reproduce/data (`--out "
                    "validation` regenerates the committed report)")
    rp.add_argument("--reading", choices=tuple(READINGS), default=None,
                    help="run one reading only (default: derived, printed and paper_fit)")
    rp.add_argument("--cache", default=None,
                    help="folder of solved cases to reuse (default DIR/reproduce/.cache)")
    rp.add_argument("--reduced", action="store_true",
                    help="lattice only: hold shear_rate, f3_coefficient and wall_friction at their derived values "
                    "(96 combinations instead of 768; what that skips is written with the results)")
    rp.add_argument("--numbers", default=None,
                    help="lattice only: the stated numbers to test, comma-separated (default all: meannu_fig4, "
                    "w02_fig4, meannu_fig5, meannu_fig9, meannu_fig10, sharpw_fig7, sharpw_fig8, numu_fig14, "
                    "numu_fig15, ksign_fig16)")
    _jobs_flag(rp, "parameter sets and existence scans solved side by side")
    for p in sub.choices.values():
        p.add_argument("--json", action="store_true",
                       help="print one JSON document on stdout (exit code, result, run record); the usual "
                       "messages go to stderr")
        p.add_argument("--quiet", action="store_true", help="no progress bar and no messages (errors still go "
                       "to stderr)")
    return ap


def _options(sf, args) -> SolverOptions:
    """The scene file's solver options with the command-line flags applied."""
    opt = sf.solver
    if args.accuracy is not None and args.tol is not None:
        raise _Usage(f"--accuracy = {args.accuracy!r} and --tol = {args.tol!r} are both given; allowed: one of them")
    tol = ACCURACIES[args.accuracy] if args.accuracy is not None else args.tol
    flags = {"formulation": args.formulation, "tol": tol,
             "continuation": False if args.no_continuation else None}
    for key, value in flags.items():
        if value is None:
            continue
        try:
            opt = replace(opt, **{key: value})
        except ValueError as e:
            raise _Usage(f"--{key.replace('_', '-')}: {e}") from None
    return opt


def _checked(fn, *args):
    """Call an input-reading function; its ValueError is bad input (exit 2)."""
    try:
        return fn(*args)
    except ValueError as e:
        raise _Usage(str(e)) from None


def _load(args):
    """The scene file (or built-in) of ``args.scene`` with ``--reading`` applied."""
    sf = _checked(load, args.scene)
    if getattr(args, "reading", None):
        sf = replace(sf, scene=sf.scene.with_(model=replace(sf.scene.model, reading=args.reading)))
    return sf


class _Run:
    """The run of one :func:`main` call, made by it and passed to the command: the arguments, --quiet,
    the output folder (created by :meth:`out_dir`, after the input checks) and the result for --json.
    Nothing of a run outlives its call: two calls, one after the other or one inside the other, share
    nothing."""

    def __init__(self, argv, quiet=False):
        self.argv = list(argv)
        self.quiet = quiet
        self.folder: RunFolder | None = None
        self.created = False
        self.result = None

    @property
    def command(self) -> str:
        return " ".join(["chute", *self.argv])

    def note(self, line):
        """A file the run leaves in place or moves aside (:mod:`bvp_chute.io.runlog`): one line on stderr."""
        if not self.quiet:
            print(f"chute: note: {line}", file=sys.stderr)

    def out_dir(self, text) -> Path:
        """The output folder, created now (after every input check), owned by this run (run.json)."""
        if not str(text).strip():
            raise _Usage(f"--out = {text!r} is not valid; allowed: a folder name (default ./out)")
        out = Path(text)
        if out.exists() and not out.is_dir():
            raise _Usage(f"--out = {text!r} is a file; allowed: a folder")
        self.created = not out.exists()
        try:
            out.mkdir(parents=True, exist_ok=True)
            if self.folder is None:
                self.folder = RunFolder(out, self.command, self.argv, notify=self.note).start()
        except ValueError as e:                    # a run.json there that chute did not write
            raise _Usage(f"--out = {text!r}: {e}") from None
        except OSError as e:
            raise _Usage(f"--out = {text!r} cannot be created ({e.strerror}); allowed: a writable folder") from None
        return out

    def abandon(self):
        """An input error after the folder was made: leave nothing this run created."""
        f = self.folder
        if f is None:
            return
        f.abandon()
        if self.created and f.out.is_dir() and not any(f.out.iterdir()):
            f.out.rmdir()


def _describe(sc) -> str:
    return " ".join(f"({k}={v:g})" if k in HEIGHT_ONLY else f"{k}={v:g}"
                    for k, v in scene_numbers(sc, given=True).items())


def _extra(sf, opt, scene=None) -> dict:
    """What summary.json records besides the solution's scalars: the input that ran."""
    return run_record(scene or sf.scene, opt, source=sf.source, method=sf.method)


#: messages are wrapped to this many columns (a failure's reason runs to 700 characters; summary.json
#: keeps it whole), continuation lines indented under their first
WIDTH = 100


def _say(text: str, indent: str = "    "):
    """Print one message wrapped to ``WIDTH`` columns, its continuation lines indented by ``indent``."""
    print(textwrap.fill(text, width=WIDTH, subsequent_indent=indent, break_long_words=False,
                        break_on_hyphens=False))


def _g(v):
    return "n/a" if v is None else f"{v:.6g}"


def _print_solution(sol, paths):
    d = sol.summary()
    verdict = f", {sol.verdict}" if sol.verdict else ""
    _say(f"{sol.scene.name}: {sol.status}{verdict} ({sol.message})")
    if sol.success:
        h, m = d["height"], d["mean_nu"]
        _say(f"  slip velocity {d['slip_velocity']:.6g}, surface velocity {d['surface_velocity']:.6g}, "
              f"flow rate {d['flow_rate']:.6g}, wall nu {d['wall_nu']:.6g}, max nu {d['max_nu']:.6g}")
        _say(f"  holdup {d['holdup']:.6g}, H(1e-2) = {_g(h['0.01'])} (1e-3: {_g(h['0.001'])}, "
              f"1e-4: {_g(h['0.0001'])}), mean nu = {_g(m['0.01'])}, regime {sol.regime}, "
              f"reading {sol.scene.model.label}, model {sol.variant}, nodes {sol.nodes}, "
              f"balances: mass {d['mass_balance_error']:.1e}, momentum {d['momentum_balance_error']:.1e}, "
              f"energy {d['energy_balance_error']:.1e}")
    elif sol.verdict:
        _say(f"  a converged {sol.verdict} state, not a flow; its profile is written, summary.json "
              "records the class, the reasons and the numbers")
    else:
        print("  no steady flowing solution was found; summary.json records the reason")
    for p in paths:
        print(f"  wrote {p}")


# ---------------------------------------------------------------- commands

def _cmd_solve(args, run) -> int:
    sf = _load(args)
    opt = _options(sf, args)
    if args.all and sf.scene.holdup is None:
        raise _Usage(_all_needs_holdup(sf, args.scene))
    if sf.method == "paper":
        if args.guess not in (None, "dilute", "dense"):
            raise _Usage(f"--guess = {args.guess!r} is not valid for the §5 scheme; allowed: 'dilute', 'dense'")
        return _crosscheck(sf, opt, run.out_dir(args.out), args.guess or "dilute", run)
    jobs = _jobs(args)
    out = run.out_dir(args.out)
    if args.all:
        return _solve_all(sf, opt, out, run, jobs, args)
    sol = solve(sf.scene, opt, guess=args.guess)
    extra = {**_extra(sf, opt), **_stability_fields(sol, args)}
    paths = write_solution(sol, out, extra=extra)
    run.result = summary_dict(sol, extra)
    _print_solution(sol, paths)
    if extra.get("stable") is not None or sol.status == "converged":
        verdict = {True: "stable", False: "unstable", None: "stability not certain"}[extra.get("stable")]
        g = extra.get("growth_rate")
        _say(f"  linear stability: {verdict} (growth rate {'-' if g is None else f'{g:.6g}'}, "
             f"{extra.get('unstable_eigenvalues')} unstable eigenvalue(s); {extra.get('stability_status')}); "
             "`chute stability` for every state")
    return 0 if sol.success else 1


def _stability_fields(sol, args) -> dict:
    """growth_rate, unstable_eigenvalues, stable, ... of a solved state (``chute stability``'s fields, on the
    light grids), or the same keys empty with the reason under --no-stability."""
    from .studies.stability import LIGHT_MESHES, LIGHT_RTOL, solution_stability
    if getattr(args, "no_stability", False):
        return {"growth_rate": None, "unstable_eigenvalues": None, "stable": None,
                "stability_status": "not computed (--no-stability)"}
    return {**solution_stability(sol).summary(), "stability_meshes": list(LIGHT_MESHES), "stability_rtol": LIGHT_RTOL}


def _all_needs_holdup(sf, given) -> str:
    """What to do when ``--all`` meets a scene that gives a height (one line)."""
    sc = sf.scene
    how = ("replace flow.height and flow.surface_nu by flow.holdup = M (any M > 0; `chute solve {0}` reports the "
           "holdup of the height's state when it finds one)")
    if sf.source == "built-in":
        return (f"--all needs a holdup; scene {given!r} gives flow.height = {sc.height:g}; allowed: a scene with "
                f"flow.holdup: write it out with `chute scenes {given} > {given}.toml`, {how.format(given)}, then "
                f"run `chute solve {given}.toml --all`")
    return (f"--all needs a holdup; {sf.source} gives flow.height = {sc.height:g}; allowed: a scene with "
            f"flow.holdup: in {sf.source}, {how.format(sf.source)}")


def _solve_all(sf, opt, out, run, jobs=1, args=None) -> int:
    from .studies.multiplicity import find_all
    with executor_for(jobs) as ex:
        sols = find_all(sf.scene, opt, executor=ex)
    flows = [s for s in sols if s.success]
    others = ", ".join(f"{sum(s.verdict == v for s in sols)} {v}" for v in ADMISSIBILITY_CLASSES[1:]
                       if any(s.verdict == v for s in sols))
    _say(f"{sf.scene.name}: {len(flows)} distinct flowing steady state(s) found"
          + (f" (and {others} converged state(s), not flows)" if others else ""))
    run.result = []
    for k, sol in enumerate(sols, 1):
        extra = {**_extra(sf, opt), **_stability_fields(sol, args)}
        paths = write_solution(sol, out / f"state_{k}", extra=extra, state=k)
        run.result.append(summary_dict(sol, {**extra, "state": k}))
        st = sol.state
        _say(f"  state {k} ({sol.verdict}, {st.regime}, start {sol.guess}): flow rate {st.flow_rate:.6g}, "
              f"slip {st.slip_velocity:.6g}, max nu {st.max_nu:.4g}, H(1e-2) {st.height[1e-2]:.4g}; "
              f"wrote {paths[0].parent}/")
    if sols:
        from .io.plots import states_figure
        print(f"  wrote {write_states_csv(sols, out / 'states.csv')}")
        fig = states_figure(sols, name=sf.scene.name, reading=sf.scene.model.label)
        print(f"  wrote {runlog.save_figure(fig, out / 'all_states.png', dpi=130)}")
    return 0 if flows else 1


#: the holdups drawn around a single requested holdup m: [min(lo, m/10), max(hi, 2 m)]
CENSUS_DRAWN = (0.1, 20.0)


def _scene_target(sc) -> dict:
    """The census target a scene gives by itself: its holdup, else its height at its surface nu."""
    if sc.holdup is not None:
        return {"holdup": sc.holdup}
    return {"height": sc.height, "surface_nu": sc.surface_nu}


def _census_task(task):
    """One census (top level: runs in a worker with --jobs)."""
    from .solve.census import census
    scene, kw = task
    return census(scene, **kw)


def _cmd_census(args, run) -> int:
    from .io import painter
    from .io.census import census_record, picture_data, write_states_csv
    sf = _load(args)
    sc = sf.scene
    if args.holdup is not None and args.height is not None:
        raise _Usage(f"--holdup = {args.holdup!r} and --height = {args.height!r} are both given; allowed: one of them")
    target, drawn = {}, None
    if args.holdup is not None:
        try:
            parts = [float(v) for v in str(args.holdup).split(":")]
        except ValueError:
            raise _Usage(f"--holdup = {args.holdup!r} is not valid; allowed: a number M > 0 or a range LO:HI "
                         "with 0 < LO < HI") from None
        if len(parts) not in (1, 2) or not all(math.isfinite(v) and 0 < v <= 1e6 for v in parts) or \
                (len(parts) == 2 and not parts[0] < parts[1]):
            raise _Usage(f"--holdup = {args.holdup!r} is not valid; allowed: a number M in (0, 1e6] or a range LO:HI "
                         "with 0 < LO < HI <= 1e6")
        target = {"holdup": parts[0] if len(parts) == 1 else tuple(parts)}
    elif args.height is not None:
        if not (math.isfinite(args.height) and 0 < args.height <= 1e6):
            raise _Usage(f"--height = {args.height!r} is not valid; allowed: 0 < height <= 1e6")
        target = {"height": args.height, "surface_nu": sc.surface_nu}
    else:
        target = _scene_target(sc)
    if isinstance(target.get("holdup"), float):
        m = target["holdup"]
        drawn = {"holdup": (min(CENSUS_DRAWN[0], m / 10.0), max(CENSUS_DRAWN[1], 2.0 * m))}
    out = run.out_dir(args.out)
    tasks = [(sc, target)] + ([(sc, drawn)] if drawn else [])
    # the picture's painter imports matplotlib while the census runs (bvp_chute.io.painter)
    with contextlib.ExitStack() as stack:
        pt = painter.start("bvp_chute.io.census_draw", "draw", warm="warm_up")
        if pt is not None:
            stack.enter_context(pt)
        with executor_for(_jobs(args)) as ex:
            results = list(imap(_census_task, tasks, ex))
        tgt = results[0]
        rng = results[1] if drawn else tgt
        paths = [write_states_csv(rng.curve, sc.model.label, out / "states.csv")]
        data = picture_data(rng, tgt if rng is not tgt or tgt.height is not None else None)
        with runlog.creating(out / "census.png") as png:
            if pt is None or not pt.paint(data, png, dpi=130):
                from .io.census_draw import draw
                draw(data).savefig(png, dpi=130)
        paths.append(png)
    rec = census_record(tgt, rng)
    if len(tgt.holdups) == 2 and tgt.height is None:
        cu = tgt.curve
        rec["states"] = [{"holdup": float(cu["holdup"][i]), "w_top": float(cu["w_top"][i]),
                          "slip_velocity": float(cu["slip_velocity"][i]),
                          "surface_velocity": float(cu["surface_velocity"][i]),
                          "height": float(cu["height"][i]) if math.isfinite(cu["height"][i]) else None,
                          "max_nu": float(cu["max_nu"][i]), "class": str(cu["class"][i]), "curve": int(cu["curve"][i])}
                         for i in range(len(cu["holdup"]))]
        flowing = any(c == "flowing" for c in cu["class"])
    else:
        flowing = any(st.flowing for st in tgt.states)
    rec.update(run_record(sc, sf.solver, source=sf.source, method="census"))
    paths.append(runlog.write_text(out / "summary.json", json.dumps(rec, indent=2, default=jsonable) + "\n"))
    run.result = rec
    where = (f"holdups {tgt.holdups[0]:g}-{tgt.holdups[1]:g}" if len(tgt.holdups) == 2 and tgt.height is None
             else f"holdup {tgt.holdups[0]:g}" if tgt.height is None else f"H({tgt.surface_nu:g}) = {tgt.height:g}")
    if len(tgt.holdups) == 2 and tgt.height is None:
        cu = tgt.curve
        counts = {c: int(np.sum(cu["class"] == c)) for c in sorted(set(cu["class"]))} if len(cu["holdup"]) else {}
        print(f"{sc.name} ({sc.model.label}): {len(cu['holdup'])} steady states on {len(set(cu['curve']))} curve(s) "
              f"for {where} (" + ", ".join(f"{n} {c}" for c, n in counts.items()) + f"), {len(tgt.folds)} fold(s)")
        for f in tgt.folds:
            print(f"  fold at holdup {f.holdup:.10g} (w_top {f.w_top:.4g}, accuracy {f.accuracy:.1e})")
    else:
        nflow = sum(st.flowing for st in tgt.states)
        print(f"{sc.name} ({sc.model.label}): {len(tgt.states)} steady state(s) at {where}, {nflow} flowing")
        for k, st in enumerate(tgt.states, 1):
            print(f"  state {k} ({st.verdict}, {st.regime}): w_top {st.w_top:.6g}, holdup {st.holdup:.6g}, slip "
                  f"{st.slip_velocity:.6g}, surface velocity {st.surface_velocity:.6g}, H(1e-2) {st.height[1e-2]:.6g}, "
                  f"max nu {st.max_nu:.4g}" + (f"; census and collocation agree to {st.agreement:.1e}"
                                                if math.isfinite(st.agreement) else "") + (f"; {st.flag}" if st.flag else ""))
    for line in _wrapped(tgt.certificate):
        print(line)
    for p in paths:
        print(f"  wrote {p}")
    return 0 if flowing else 1


def _cmd_stability(args, run) -> int:
    """Every census state at the holdup or height, with its linear stability; exit 0 when a flowing state
    is stable, 1 when none is."""
    from .io.stability import stability_figure
    from .solve.census import census
    from .studies.stability import StabilityOptions, census_stability
    sf = _load(args)
    sc = sf.scene
    if args.holdup is not None and args.height is not None:
        raise _Usage(f"--holdup = {args.holdup!r} and --height = {args.height!r} are both given; allowed: one of them")
    if args.holdup is not None and not (math.isfinite(args.holdup) and 0 < args.holdup <= 1e6):
        raise _Usage(f"--holdup = {args.holdup!r} is not valid; allowed: 0 < holdup <= 1e6")
    if args.height is not None and not (math.isfinite(args.height) and 0 < args.height <= 1e6):
        raise _Usage(f"--height = {args.height!r} is not valid; allowed: 0 < height <= 1e6")
    opt = StabilityOptions()
    if args.meshes is not None:
        try:
            opt = StabilityOptions(meshes=tuple(int(v) for v in args.meshes.split(",")))
        except ValueError:
            raise _Usage(f"--meshes = {args.meshes!r} is not valid; allowed: increasing integers N1,N2,... in "
                         "[8, 2000], two or more") from None
    from .solve.unsteady import not_covered
    if not_covered(sc.wall):
        raise _Usage(not_covered(sc.wall))
    if args.holdup is not None:
        target = {"holdup": args.holdup}
    elif args.height is not None:
        target = {"height": args.height, "surface_nu": sc.surface_nu}
    else:
        target = _scene_target(sc)
    out = run.out_dir(args.out)
    c = census(sc, **target)
    pairs = census_stability(c, opt)
    states = []
    for st, sb in pairs:
        d = st.summary()
        d.update(sb.summary())
        states.append(d)
    rec = {"scene": sc.name, "reading": sc.model.label, "holdup": c.holdups[0] if c.height is None else None,
           "height": c.height, "surface_nu": c.surface_nu if c.height is not None else None,
           "states": states, "n_states": len(states), "n_stable": sum(bool(sb.stable) for _, sb in pairs),
           "certificate": c.certificate, "meshes": list(opt.meshes), "rtol": opt.rtol}
    rec.update(run_record(sc, sf.solver, source=sf.source, method="stability"))
    paths = [runlog.save_figure(stability_figure(sc, pairs), out / "stability.png", dpi=120),
             runlog.write_text(out / "summary.json", json.dumps(rec, indent=2, default=jsonable) + "\n")]
    run.result = rec
    where = f"holdup {c.holdups[0]:g}" if c.height is None else f"H({c.surface_nu:g}) = {c.height:g}"
    print(f"{sc.name} ({sc.model.label}): {len(pairs)} steady state(s) at {where}; grids {opt.meshes}")
    for k, (st, sb) in enumerate(pairs, 1):
        verdict = "stable" if sb.stable else "unstable" if sb.stable is False else "sign not certain"
        print(f"  state {k} ({st.verdict}): slip {st.slip_velocity:.6g}, max nu {st.max_nu:.4g}: {verdict}, growth rate "
              f"{sb.growth_rate:.9g}, {sb.unstable_eigenvalues} unstable eigenvalue(s) [{sb.status}]")
        for line in _wrapped(sb.message, indent="    "):
            print(line)
    for line in _wrapped(c.certificate):
        print(line)
    for p in paths:
        print(f"  wrote {p}")
    return 0 if any(st.flowing and sb.stable for st, sb in pairs) else 1


def _wrapped(text, width=100, indent="  "):
    import textwrap
    return textwrap.wrap(text, width=width, initial_indent=indent, subsequent_indent=indent + "  ")


def _cmd_crosscheck(args, run) -> int:
    sf = _load(args)
    return _crosscheck(sf, sf.solver, run.out_dir(args.out), args.guess, run)


def _crosscheck(sf, opt, out, guess, run) -> int:
    """Both solvers on one scene; exit 0 when both converge to the same regime."""
    from .studies.crosscheck import crosscheck
    if sf.scene.holdup is None:
        pre = solve(sf.scene, opt)
        if not pre.success:
            _say(f"{sf.scene.name}: no comparison (the scene gives a height and the collocation solve found no "
                  f"flowing state: {pre.status}, so there is no holdup for the §5 scheme)")
            return 1
    res = crosscheck(sf.scene, solver_options=opt, guess=guess)
    paths = write_crosscheck(res, out, title=sf.scene.name)
    run.result = {k: v for k, v in res.items() if not k.startswith("_")}
    p, c = res["paper"], res["collocation"]
    _say(f"{sf.scene.name}: paper scheme {p['status']} in {res['paper_iterations']} iterations "
          f"({res['paper_time_s']:.2f} s); collocation {c['status']} ({c.get('regime')}, "
          f"{res['collocation_nodes']} nodes, {res['collocation_time_s']:.2f} s)")
    cmp_ = res.get("comparison")
    if cmp_:
        for k, v in cmp_["scalars"].items():
            print(f"  {k}: paper {v['paper']:.6g}, collocation {v['collocation']:.6g}, "
                  f"relative difference {v['rel']:.2e}")
        for k, v in cmp_.get("profiles", {}).items():
            print(f"  max |{k}_paper - {k}_collocation| = {v['max_abs']:.3g} ({v['max_rel']:.2e} of max |{k}|)")
    else:
        _say(f"  not compared: {p.get('message', '')}")
    print("  wrote " + ", ".join(map(str, paths)))
    return 0 if res["agree"] else 1


def _cmd_branch(args, run) -> int:
    from .io.plots import plot_branch
    from .studies.branch import follow_both
    sf = _load(args)
    if args.param not in CONTINUABLE:
        raise _Usage(f"--param = {args.param!r} is not valid; allowed: {', '.join(CONTINUABLE)}")
    try:
        lo, hi = (float(v) for v in args.range.split(":"))
    except ValueError:
        raise _Usage(f"--range = {args.range!r} is not valid; allowed: A:B with numbers A < B") from None
    if not lo < hi:
        raise _Usage(f"--range = {args.range!r} is not valid; allowed: A:B with A < B")
    if args.max_points < 3:
        raise _Usage(f"--max-points = {args.max_points} is not valid; allowed: an integer >= 3")
    _branch_y(args.y)
    if args.param != "holdup" or sf.scene.holdup is not None:
        v0 = float(getattr(sf.scene, args.param))
        if not lo <= v0 <= hi:
            raise _Usage(f"--range = {args.range!r} does not contain the scene's {args.param} = {v0:g}")
    out = run.out_dir(args.out)
    opt = replace(sf.solver, formulation="overburden")
    start = solve(sf.scene, opt, guess=args.guess)
    if start.status != "converged":
        _say(f"{sf.scene.name}: no start ({start.status}: {start.message})")
        _say("  " + _no_start_hint(sf, args, opt))
        return 1
    if sf.scene.holdup is None:                # a height scene: branch from the state at the holdup found
        start = replace(start, scene=sf.scene.with_(height=None, holdup=start.holdup))
        v0 = float(getattr(start.scene, args.param))
        if not lo <= v0 <= hi:
            _say(f"{sf.scene.name}: the height target's state has {args.param} = {v0:g}, outside --range "
                  f"{args.range}; nothing followed")
            return 1
    br = follow_both(start, args.param, lo, hi, max_points=args.max_points, options=replace(opt, continuation=False))
    label = sf.scene.model.label
    exchange = None
    if not args.no_stability:
        from .studies.stability import LIGHT_MESHES, LIGHT_RTOL, branch_stability
        exchange = {"meshes": list(LIGHT_MESHES), "rtol": LIGHT_RTOL, "folds": branch_stability(br)}
    paths = [write_branch_csv(br, out / "branch.csv"),
             write_branch_json(br, out / "branch.json", scene=sf.scene.name, reading=label, start=start,
                               extra=None if exchange is None else {"stability": exchange}),
             plot_branch(br, out / "branch.png", title=sf.scene.name, y=args.y, reading=label)]
    run.result = {"param": args.param, "points": len(br.points), "stop_reason": br.stop_reason, "folds": br.folds,
                  "stability": exchange,
                   "classes": {v: sum(p.solution.verdict == v for p in br.points)
                               for v in ADMISSIBILITY_CLASSES}}
    counts = ", ".join(f"{sum(p.solution.verdict == v for p in br.points)} {v}"
                       for v in ADMISSIBILITY_CLASSES)
    _say(f"{sf.scene.name}: {len(br.points)} points in {args.param} from {v0:g} "
          f"({start.state.regime} {start.verdict} start; {counts}), {br.wall_time_s:.1f} s; "
          f"stopped: {br.stop_reason}")
    for k, f in enumerate(br.folds):
        ex = "" if exchange is None else (lambda e: "; stability not known on both sides" if e["exchange"] is None else
                                          f"; unstable eigenvalues {e['counts'][0]} -> {e['counts'][1]}"
                                          + ("" if e["exchange"] else " (NO exchange of stability: check)"))(
                                              exchange["folds"][k])
        _say(f"  fold at {args.param} = {f['value']:.6g} (accuracy {f['accuracy']:.1e}), on a {f['verdict']} "
              f"part of the branch: flow rate {f['flow_rate']:.6g}, slip {f['slip_velocity']:.4g}, "
              f"max nu {f['max_nu']:.4g}{ex}")
    for p in paths:
        print(f"  wrote {p}")
    return 0


def _no_start_hint(sf, args, opt) -> str:
    """What to try when ``chute branch`` finds no start: the states the census finds, if any."""
    every = f"`chute census {args.scene}` lists every steady state"
    other = "; under another --reading the states differ (the paper's wall terms as printed: --reading printed)"
    if args.guess is None:
        return f"the census found no steady state to start from: {every}{other}"
    alt = solve(sf.scene, opt)                 # the census, as chute solve runs it
    if alt.status == "converged" and alt.state is not None:
        n = alt.census["states"] if alt.census else 1
        return (f"without --guess {args.guess}, the census finds {n} state(s), and the branch starts from the "
                f"densest flowing one, a {alt.state.regime} {alt.verdict} state, under the {sf.scene.model.label} "
                f"reading; {every}{other}")
    return f"the census finds no state to start from either ({alt.status}): {every}{other}"


def _branch_y(y):
    if y not in BRANCH_COLUMNS:
        raise _Usage(f"--y = {y!r} is not valid; allowed: {', '.join(BRANCH_COLUMNS)}")
    return y


PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def _cmd_plot(args, run) -> int:
    """Redraw (one DIR) or overlay (several) saved results; reads files only, never solves."""
    from .io import plots, saved
    if args.y is not None:
        _branch_y(args.y)
    kinds = []
    for d in args.dirs:
        kind = folder_kind(d)
        if kind is None:
            what = "does not exist" if not Path(d).exists() else "is not a folder chute wrote"
            raise _Usage(f"DIR = {d!r} {what}; allowed: a folder with " + ", ".join(
                f"{v} ({k})" for k, v in KINDS.items()))
        if args.y is not None and kind != "branch":
            raise _Usage(f"--y = {args.y!r} is not valid for DIR = {d!r} (a {kind} folder, drawn as profiles against "
                         "eta); allowed: --y with a branch folder only")
        kinds.append(kind)
    if len(args.dirs) > 1 and "branch" in kinds:
        bad = args.dirs[kinds.index("branch")]
        raise _Usage(f"DIR = {bad!r} is a branch folder; allowed: one branch folder alone, or several profile, "
                     "sweep or solve --all folders to overlay")
    if args.out is not None:
        out = Path(args.out)
        if not str(args.out).strip() or out.suffix.lower() not in PLOT_SUFFIXES:
            raise _Usage(f"--out = {args.out!r} is not valid; allowed: a file name ending in "
                         + ", ".join(PLOT_SUFFIXES))
        if out.is_dir():
            raise _Usage(f"--out = {args.out!r} is a folder; allowed: a file name ending in "
                         + ", ".join(PLOT_SUFFIXES))
    else:
        out = Path(args.dirs[0]) / "replot.png" if len(args.dirs) == 1 else Path("overlay.png")
    try:
        labels = None
        if len(args.dirs) == 1:
            fig, what = _replot(args.dirs[0], kinds[0], args.y or "flow_rate", plots, saved)
        else:
            items = []
            for d, kind in zip(args.dirs, kinds):
                items += _profiles_of(d, kind, saved, tag=True)
            labels = [p.label for p in items]
            fig = plots.profiles_figure(items, title=f"{len(items)} saved states from {len(args.dirs)} folders")
            what = f"{len(items)} profiles overlaid"
    except (OSError, ValueError, KeyError, IndexError) as e:
        raise _Usage(f"DIR = {args.dirs[0]!r} cannot be read ({_one_line(e)}); allowed: a folder as chute "
                     "wrote it") from None
    if fig is None:
        print(f"{args.dirs[0]}: nothing to draw ({what}); nothing written")
        return 1
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.out is None:                       # the default name: a user's own file of that name is kept
        runlog.writing_extra(out, notify=run.note)
    fig.savefig(out, dpi=130)
    # recorded in the run.json of the folder it lands in, so that folder's next run removes it if unchanged
    recorded = runlog.record_extra(out, run.command)
    run.result = {"file": str(out), "kinds": kinds, "drawn": what, "recorded_in_run_json": recorded}
    if labels is not None:
        run.result["labels"] = labels
    print(f"{what}; wrote {out}")
    return 0


def _state_class(p) -> str:
    """'dilute flowing', 'dense plug', or 'no converged state (status)': the class of a saved state."""
    if not p.converged:
        return f"no converged state ({p.status or 'failed'})"
    return f"{p.regime} {p.verdict}" if p.regime else p.verdict


def _profiles_of(d, kind, saved, tag=False):
    """The saved profiles of one folder, labelled (with the folder's name when ``tag``): an overlay
    names each curve's folder, scene or value, reading and class (``out: fig9, derived, dilute flowing``)."""
    from .io.plots import param_label
    name = Path(d).name or str(d)
    head = f"{name}: " if tag else ""
    if kind == "profile":
        p = saved.load_profile(d)
        p.label = head + (f"{p.name}, {p.reading}, {_state_class(p)}" if tag else p.name)
        return [p]
    if kind == "sweep":
        sw = saved.load_sweep(d)
        try:
            texts = value_texts(sw.values)
        except ValueError:                   # a folder of an earlier version with a value twice
            texts = [f"{v:g}" for v in sw.values]
        for v, t, p in zip(sw.values, texts, sw.profiles):
            p.label = head + param_label(sw.param, v, t) + (f", {p.reading or sw.reading}, {_state_class(p)}"
                                                            if tag else "")
        return sw.profiles
    out = saved.load_states(d)
    for p in out:
        p.label = head + f"state {p.state}" + (f", {p.reading}" if tag else "") + \
            f": {_state_class(p)}, slip {p.slip_velocity:.3g}"
    return out


def _replot(d, kind, y, plots, saved):
    """(Figure or None, what was drawn) for one folder."""
    if kind == "branch":
        b = saved.load_branch(d)
        if not len(b.value):
            return None, "a branch without points"
        return plots.branch_figure(b, y=y), f"branch of {len(b.value)} points in {b.param} ({y})"
    if kind == "sweep":
        sw = saved.load_sweep(d)
        if not any(p.converged for p in sw.profiles):
            return None, "no value of the sweep converged"
        return plots.sweep_figure(sw.param, sw.values, sw.profiles, sw.name, sw.reading), \
            f"sweep of {len(sw.values)} values in {sw.param}"
    if kind == "states":
        profs = saved.load_states(d)
        if not profs:
            return None, "no state_K folder"
        return plots.states_figure(profs, name=profs[0].name, reading=profs[0].reading), f"{len(profs)} states"
    p = saved.load_profile(d)
    if not p.converged:
        return None, f"the solve found no converged state: {p.status}"
    return plots.profiles_figure([p]), f"profile of {p.name} ({plots.state_words(p)})"


def _cmd_check(args, run) -> int:
    sf = _load(args)
    sc, opt = sf.scene, sf.solver
    m = sc.model
    sw = ", ".join(f"{k}={v}" for k, v in m.switches.items())
    print(f"{sf.source}: valid scene {sc.name!r}: {_describe(sc)}")
    run.result = {"valid": True, "scene": sc.name, **run_record(sc, opt, source=sf.source, method=sf.method)}
    print(f"  model {m.variant}, reading {m.label} ({sw}); solver {sf.method}, "
          f"formulation {opt.formulation}, tol {opt.tol:g}, continuation {opt.continuation}")
    return 0


def _cmd_scenes(args, run) -> int:
    if args.name:
        sc = _checked(scenes.builtin, args.name)
        if args.reading:
            sc = sc.with_(model=replace(sc.model, reading=args.reading))
        note = scenes.NOTES.get(args.name, "")
        print(to_toml(sc, comment=f"Built-in scene {args.name} (Cao, Ahmadi & Massoudi 1996, §6)."
                      + (f"\n{note}" if note else "")), end="")
        return 0
    for names in scenes.FIGURES.values():
        for name in names:
            mark = " *" if "chosen" in scenes.NOTES.get(name, "") else ""
            print(f"{name:14s} {_describe(scenes.BUILTIN[name])}{mark}")
    print("* a value not stated in the paper, chosen; `chute scenes NAME` prints the scene as a "
          "scene file with the reason")
    return 0


def _cmd_report(args, run) -> int:
    try:
        from symbolic.report import TITLE, build_report
        from symbolic.report.doc import render_md, render_tex
    except ImportError as e:
        raise _Usage(f"the report needs sympy and the symbolic package ({e}); "
                     "install with pip install -e '.[symbolic]'") from None
    out = run.out_dir(args.out)
    doc, _ = build_report()
    # what symbolic.report.write_report writes, through the run's record of its files
    for p in (runlog.write_text(out / "derivation.md", render_md(doc), encoding="utf-8"),
              runlog.write_text(out / "derivation.tex", render_tex(doc, TITLE), encoding="utf-8")):
        print(f"wrote {p}")
    return 0


def _parse_values(text: str) -> list[float]:
    bad = _Usage(f"--values = {text!r} is not valid; allowed: A:B:N (N >= 1 values from A to B, "
                 f"ends included, N <= {MAX_SWEEP_VALUES}) or a comma-separated list of numbers")
    try:
        if ":" in text:
            a, b, n = text.split(":")
            a, b, n = float(a), float(b), int(n)
            if not 1 <= n <= MAX_SWEEP_VALUES:
                raise bad
            vals = [a] if n == 1 else [a + (b - a) * i / (n - 1) for i in range(n)]
        else:
            vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise bad from None
    if not vals or len(vals) > MAX_SWEEP_VALUES or not all(math.isfinite(v) for v in vals):
        raise bad
    return vals


def _jobs(args) -> int:
    if args.jobs < 1:
        raise _Usage(f"--jobs = {args.jobs!r} is not valid; allowed: an integer >= 1")
    return args.jobs


def _cmd_sweep(args, run) -> int:
    from .io.plots import sweep_figure
    from .studies.sweep import sweep
    sf = _load(args)
    opt = _options(sf, args)
    param = args.param
    if param not in SWEEPABLE:
        raise _Usage(f"--param = {param!r} is not valid; allowed: {', '.join(SWEEPABLE)}")
    values = _parse_values(args.values)
    for v in values:
        try:
            scene_at(sf.scene, param, v)
        except ValueError as e:
            raise _Usage(f"--values: {e}") from None
    try:
        texts = dict(zip(values, value_texts(values)))            # distinct values, distinct folders
    except ValueError as e:
        raise _Usage(f"--values = {args.values!r}: {e}") from None
    jobs = _jobs(args)
    out = run.out_dir(args.out)
    bar = Progress(len(values), f"sweep {param}", quiet=args.quiet or args.json)
    done, folders = [], set()

    def each(v, sol, reached, seconds):
        folder = value_folder(param, texts[v])
        write_solution(sol, out / folder, extra={**_extra(sf, opt, scene_at(sf.scene, param, v)),
                                                 "reached": reached}, picture=args.pictures)
        folders.add(folder)
        done.append(sweep_row(param, v, sol, reached, folder))
        write_sweep_rows(done, out / "sweep.csv")      # a partial table survives ^C
        bar.step(f"{param} = {texts[v]}: {sol.status} ({seconds:.1f} s)")

    with executor_for(jobs) as ex:
        sw = sweep(sf.scene, param, values, opt, on_result=each,
                   on_branch_end="cold" if args.past_folds else "stop", executor=ex, chunks=jobs)
    bar.close()
    sols, how = sw.solutions, sw.reached
    rows = [sweep_row(param, v, s_, r_, value_folder(param, texts[v])) for v, s_, r_ in zip(values, sols, how)]
    paths = [write_sweep_rows(rows, out / "sweep.csv")]     # in value order, not-attempted values too
    run.result = {"branch_end": sw.branch_end or None, "rows": rows}
    if sw.branch_end:
        _say(f"the branch ended {sw.branch_end}" + ("" if args.past_folds else
              "; the values beyond were not attempted (--past-folds solves them from cold starts)"))
    if any(s.status == "converged" for s in sols):
        fig = sweep_figure(param, values, sols, name=sf.scene.name, reading=sf.scene.model.label)
        paths.append(runlog.save_figure(fig, out / "profiles.png", dpi=130))
    for v, s, r in zip(values, sols, how):
        extra = (f"slip {s.slip_velocity:.4g}, flow rate {s.flow_rate:.4g}, max nu {s.max_nu:.4g}"
                 if s.success else s.message[:160])
        label = s.status + (f" ({s.verdict})" if s.verdict else "")
        print(f"{param} = {texts[v]:<10s} {label:24s} {extra}  [{r}]")
    for p in paths:
        print(f"wrote {p}")
    # the folders actually written (each value has its own: value_texts keeps them apart)
    print(f"wrote {len(folders)} folder(s) {out}/{param}_*/ (profile.csv, summary.json"
          + (", profile.png)" if args.pictures else ")"))
    if sw.n_flowing < len(sols):
        print(f"{len(sols) - sw.n_flowing} of {len(sols)} values found no flowing state")
        return 1
    return 0


def _cmd_bench(args, run) -> int:
    from .io.workprecision import write
    from .studies.workprecision import NS, STATES, TOLS, study
    if args.repeats < 1:
        raise _Usage(f"--repeats = {args.repeats!r} is not valid; allowed: an integer >= 1")
    out = run.out_dir(args.out)
    states = ("fig9 dilute, derived",) if args.quick else tuple(STATES)
    repeats = 2 if args.quick else args.repeats
    total = repeats * len(states) * (2 * len(TOLS) + len(NS))
    bar = Progress(total, "bench", unit="run", quiet=args.quiet or args.json)
    res = study(states=states, repeats=repeats, progress=bar.step)
    bar.close()
    for p in write(res, out):
        print(f"wrote {p}")
    return 0


def _cmd_extremes(args, run) -> int:
    from .io.extremes import counts, write
    from .studies.extremes import cells, run_cell, worst_balance
    jobs = _jobs(args)
    out = run.out_dir(args.out)
    todo = cells(quick=args.quick)
    bar = Progress(len(todo), "extremes", unit="cell", quiet=args.quiet or args.json)
    rows = []
    with executor_for(jobs) as ex:
        for r in imap(run_cell, todo, ex):
            rows.append(r)
            bar.step(f"{r['factor']} = {r['label']}: {r['outcome']} ({r['seconds']:.1f} s)")
    bar.close()
    c = counts(rows)
    wb = worst_balance(rows)
    title = (f"Robustness grid ({len(rows)} cells): " + ", ".join(f"{o} {n}" for o, n in c.items() if n)
             + ("" if math.isnan(wb) else f"; worst balance error of a flow {wb:.0e}"))
    for p in write(rows, out, title):
        print(f"wrote {p}")
    _say(title)
    return 1 if c["error"] else 0


def _cmd_reproduce(args, run) -> int:
    from .reproduce.cases import parse_target
    from .reproduce.report import reproduce
    if args.target.strip().lower() == "lattice":
        return _reproduce_lattice(args, run)
    if args.reduced or args.numbers:
        raise _Usage("--reduced and --numbers are not valid for this target; allowed: only with the target lattice")
    _checked(parse_target, args.target)
    jobs = _jobs(args)
    path = reproduce(args.target, run.out_dir(args.out), reading=args.reading, cache_dir=args.cache,
                     quiet=args.quiet, jobs=jobs)
    print(f"wrote {path} and {path.parent / 'reproduce'}/")
    return 0


def _reproduce_lattice(args, run) -> int:
    from .reproduce import lattice
    from .studies.parallel import executor_for
    jobs = _jobs(args)
    out = run.out_dir(args.out)
    prog = Progress(0, "lattice", unit="model", quiet=args.quiet)
    with executor_for(jobs) as ex:
        nums = [n.strip() for n in args.numbers.split(",")] if args.numbers else None
        if nums:
            _checked(lattice.run_lattice_check, nums)
        res = lattice.main(out, cache_dir=args.cache, executor=ex, progress=lambda m: prog.step(m),
                           reduced=args.reduced, numbers=nums, command=run.command,
                           total=prog.set_total)
    prog.close()
    print(res["summary"][0])
    print(f"wrote {', '.join(str(f) for f in res['files'])}")
    return 0


_COMMANDS = {"census": _cmd_census, "stability": _cmd_stability, "bench": _cmd_bench, "extremes": _cmd_extremes, "reproduce": _cmd_reproduce, "solve": _cmd_solve, "check": _cmd_check, "sweep": _cmd_sweep, "scenes": _cmd_scenes,
             "report": _cmd_report, "crosscheck": _cmd_crosscheck, "branch": _cmd_branch, "plot": _cmd_plot}


def _one_line(e) -> str:
    return " ".join(str(e).split())


def main(argv=None) -> int:
    """Run the command line; returns the exit code (0 a flow, 1 none, 2 invalid input, 130 interrupted,
    141 stdout closed by its reader)."""
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"chute: warning: {_one_line(message)}", file=sys.stderr)

    argv = list(sys.argv[1:] if argv is None else argv)
    run = _Run(argv)
    real_stdout = sys.stdout
    as_json = False
    with warnings.catch_warnings():
        warnings.showwarning = show
        try:
            args = _parser().parse_args(argv)
            as_json = args.json
            run.quiet = args.quiet
            sink = open(os.devnull, "w") if args.quiet else (sys.stderr if args.json else real_stdout)
            try:
                with contextlib.redirect_stdout(sink), _lost_interrupts() as lost:
                    rc = _COMMANDS[args.cmd](args, run)
                    if lost:                   # a Ctrl-C that Python dropped inside a callback of its own
                        raise KeyboardInterrupt
            finally:
                if args.quiet:
                    sink.close()
            rec = run.folder.finish("complete", rc) if run.folder else None
            if args.json:
                print(json.dumps({"exit_code": rc, "interrupted": False, "result": run.result, "run": rec}, indent=1,
                                 default=jsonable), file=real_stdout)
            return rc
        except _Usage as e:
            run.abandon()
            for line in str(e).splitlines() or [""]:      # one line a problem (a scene file's every error)
                print(f"chute: error: {_one_line(line)}", file=sys.stderr)
            return 2
        except BrokenPipeError:
            # the reader of stdout went away (``chute scenes | head -2``): stop quietly, as a filter
            # does when SIGPIPE ends it, with its exit code 128 + 13
            if run.folder:
                run.folder.finish("interrupted", EXIT_PIPE)
            _silence(real_stdout)
            return EXIT_PIPE
        except OSError as e:
            if run.folder:
                run.folder.finish("failed", 2)
            print(f"chute: error: cannot write {e.filename!r} ({e.strerror})", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            where, rec = "", None
            if run.folder:
                rec = run.folder.finish("interrupted", 130)
                where = f"; {run.folder.out / RUN_FILE} marks the run interrupted"
            print(f"chute: interrupted{where}", file=sys.stderr)
            if as_json:                        # a reader of --json always gets its one document
                with contextlib.suppress(OSError):
                    print(json.dumps({"exit_code": 130, "interrupted": True, "result": run.result, "run": rec},
                                     indent=1, default=jsonable), file=real_stdout)
            return 130
        except BaseException:
            if run.folder:                     # a defect: its traceback follows; run.json keeps what was written
                run.folder.finish("failed", None)
            raise


#: the exit code of a command whose stdout was closed by its reader (killed by SIGPIPE: 128 + 13)
EXIT_PIPE = 141


@contextlib.contextmanager
def _lost_interrupts():
    """Keep the Ctrl-C that Python would drop.

    A KeyboardInterrupt raised while the interpreter runs a callback of its own (a weakref callback of
    the import system's module locks, a ``__del__``) cannot propagate: Python prints "Exception ignored
    in ..." and goes on, and the command would finish with exit 0 as if never interrupted. While the
    command runs, such an interrupt is recorded here instead of printed and raised again in the next
    Python function the main thread enters (a one-shot trace function), so that the work stops there;
    the yielded list is non-empty when one was seen, and :func:`main` then ends the run as interrupted
    even if the work completed first.
    """
    import threading
    seen: list = []
    previous_hook = sys.unraisablehook

    def deliver(frame, event, arg):
        sys.settrace(None)
        raise KeyboardInterrupt

    def hook(unraisable):
        if not issubclass(unraisable.exc_type, KeyboardInterrupt):
            previous_hook(unraisable)
            return
        seen.append(unraisable.exc_type)
        if threading.current_thread() is threading.main_thread() and sys.gettrace() is None:
            sys.settrace(deliver)             # not under a debugger or a coverage tracer: leave theirs

    sys.unraisablehook = hook
    try:
        yield seen
    finally:
        sys.unraisablehook = previous_hook
        if sys.gettrace() is deliver:
            sys.settrace(None)


def _silence(stream):
    """Point a closed pipe's file descriptor at /dev/null, so the interpreter's flush at exit
    does not print "Exception ignored ... BrokenPipeError" (the recipe of Python's signal docs)."""
    try:
        fd = stream.fileno()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    except (AttributeError, OSError, ValueError):     # not a real file (a test's capture): nothing to do
        pass


if __name__ == "__main__":
    sys.exit(main())
