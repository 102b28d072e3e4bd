"""What the common studies cost, as ratios against a baseline checkout measured in the same run.

Run:  git worktree add ../baseline ed0f5c2          # the code before the speed work (issue 20's reference)
      python validation/benchmark_studies.py --baseline ../baseline [--quick] [--out DIR]

Each study runs as a subprocess with PYTHONPATH set to the baseline checkout and then to this
one (alternating which goes first over the repeats), so both see the same machine load; the
ratio baseline/current is the speed-up.  The studies:

* ``sweep100``: ``chute sweep fig9 --param alpha_deg --values 20.7:21.7:100`` (the baseline also
  draws one picture per value; here ``--pictures`` asks for that, and is timed too);
* ``existence``: ``validation/existence_map.py`` (figure 9's parameters over 66 (alpha, holdup)
  cells plus conclusion (i)'s 39 cells), each checkout running its own script; the per-cell
  counts must be identical; here also with ``--jobs 2``;
* ``failing``: cold solves that find no flowing state (figures 5, 6, 8, 11 at 18 deg, 14 at
  mu = 0.1, 17 at r = 0.8, and figure 3 at 10 deg): the slowest single solve;
* ``single``: 20 cold solves of figure 9 (the census and its polish now; the initial guesses before), in
  five rounds alternating the sides;
* ``census``: the census of figure 9's whole scene (holdups 0.1-20) in the library, and end to end as
  ``chute census fig9 --holdup 0.1:20`` against the baseline's ``chute solve fig9 --all`` (24 starts at
  one holdup), seven of each, alternating (and the census with its picture drawn in-process), and a
  15-angle map (figure 9's scene at 16-30 deg, each angle's whole solution set); the library times
  are medians of several calls.

Both checkouts' bytecode is compiled first (``compileall``), as an installed package's is.

Writes DIR/benchmark_studies.md and .json (default DIR out/validation; ``--out
validation/results`` updates the committed table).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

FAILING = '''
import time, warnings, json, sys
warnings.simplefilter("ignore")
from bvp_chute import BUILTIN, solve
names = ["fig5", "fig6", "fig8", "fig11_alpha18", "fig14_mu0.1", "fig17_r0.8"]
out = {}
for n in names:
    t = time.perf_counter(); s = solve(BUILTIN[n]); out[n] = [time.perf_counter() - t, s.status]
sc = BUILTIN["fig3_s0"].with_(alpha_deg=10.0)
t = time.perf_counter(); s = solve(sc); out["fig3_s0 at 10 deg"] = [time.perf_counter() - t, s.status]
print(json.dumps(out))
'''
#: end-to-end runs of each side (census against solve --all), alternating
E2E_RUNS = 7
#: rounds of the 20 cold solves on each side, alternating
SINGLE_ROUNDS = 5
CENSUS = '''
import time, warnings, json
warnings.simplefilter("ignore")
from bvp_chute import BUILTIN
from bvp_chute.solve.census import census, CensusOptions
opt = CensusOptions(polish=False)
import sys
from bvp_chute.solve import jit
census(BUILTIN["fig9"], holdup=(0.1, 20.0), options=opt)          # imports and first-call costs
times = []
for _ in range(3 if "--no-fifteen" in sys.argv else 5):          # the median of several calls
    t = time.perf_counter()
    c = census(BUILTIN["fig9"], holdup=(0.1, 20.0), options=opt)
    times.append(time.perf_counter() - t)
one = sorted(times)[len(times) // 2]
if "--no-fifteen" in sys.argv:
    print(json.dumps({"scene_s": one, "scene_s_all": times, "points": int(len(c.curve["holdup"])),
                      "compiled": jit.available()}))
    raise SystemExit
t = time.perf_counter()
flowing = 0
for a in range(16, 31):
    ca = census(BUILTIN["fig9"].with_(alpha_deg=float(a)), holdup=(0.1, 20.0), options=opt)
    flowing += int(sum(ca.curve["class"] == "flowing")) if len(ca.curve["holdup"]) else 0
fifteen = time.perf_counter() - t
print(json.dumps({"scene_s": one, "scene_s_all": times, "points": int(len(c.curve["holdup"])),
                  "folds": [f.holdup for f in c.folds],
                  "fifteen_s": fifteen, "fifteen_flowing_points": flowing, "compiled": jit.available()}))
'''
SINGLE = '''
import time, warnings, json
warnings.simplefilter("ignore")
from bvp_chute import BUILTIN, solve
solve(BUILTIN["fig9"])
t = time.perf_counter()
for _ in range(20):
    s = solve(BUILTIN["fig9"])
print(json.dumps({"per_solve_s": (time.perf_counter() - t) / 20, "slip": s.slip_velocity}))
'''


def run(cmd, checkout: Path, cwd: Path, timeout=7200, extra_env=None):
    env = {**os.environ, "PYTHONPATH": str(checkout), "PYTHONWARNINGS": "ignore", **(extra_env or {})}
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    return time.perf_counter() - t, p


def counts(csv_path: Path) -> list:
    rows = csv_path.read_text().splitlines()[1:]
    return [tuple(r.split(",")[:4]) for r in rows]


def part_b(md_path: Path) -> list:
    text = md_path.read_text()
    return [ln for ln in text.split("## B.")[1].splitlines() if ln.startswith("| fig")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="a checkout of the code to compare with")
    ap.add_argument("--out", default="out/validation", help="output folder (default out/validation)")
    ap.add_argument("--quick", action="store_true", help="the existence map's --quick grid, sweep of 30 values")
    ap.add_argument("--only", default="sweep,single,failing,existence,census",
                    help="comma-separated studies to run (default all); the others are kept from DIR's "
                    "benchmark_studies.json")
    args = ap.parse_args(argv)
    only = set(args.only.split(","))
    bad = only - {"sweep", "single", "failing", "existence", "census"}
    if bad:
        raise SystemExit(f"--only = {args.only!r} is not valid; allowed: sweep, single, failing, existence, census")
    base = Path(args.baseline).resolve()
    if not (base / "bvp_chute").is_dir():
        raise SystemExit(f"--baseline = {args.baseline!r} is not valid; allowed: a checkout holding bvp_chute/")
    sides = {"baseline": base, "current": HERE}
    # both sides with their bytecode written, as an installed package has it: where the environment sets
    # PYTHONDONTWRITEBYTECODE, a module edited since its last compilation would be compiled again in
    # every timed process (0.17 s for all of bvp_chute), and only on the side that was edited
    for d in sides.values():
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(d / "bvp_chute")], check=True,
                       env={k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"})
    old = Path(args.out) / "benchmark_studies.json"
    res = json.loads(old.read_text()) if old.exists() else {}
    res["load_average_at_start"] = os.getloadavg()
    py = sys.executable
    n_sweep = 30 if args.quick else 100
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if "sweep" in only:
            sweep = [py, "-m", "bvp_chute", "sweep", "fig9", "--param", "alpha_deg", "--values",
                     f"20.7:21.7:{n_sweep}"]
            r = {}
            for side in ("baseline", "current"):
                dt, p = run(sweep + ["--out", f"sw_{side}"], sides[side], tmp)
                r[side] = dt
            dt, p = run(sweep + ["--out", "sw_pics", "--pictures"], HERE, tmp)
            r["current --pictures"] = dt
            res["sweep"] = dict(values=n_sweep, seconds=r, ratio=r["baseline"] / r["current"])
            print("sweep", res["sweep"], flush=True)
        for key, code in (("single", SINGLE), ("failing", FAILING)):
            if key not in only:
                continue
            r = {}
            for side in ("current", "baseline"):
                dt, p = run([py, "-c", code], sides[side], tmp)
                r[side] = json.loads(p.stdout.strip().splitlines()[-1]) if p.returncode == 0 else p.stderr[-500:]
            res[key] = r
            print(key, r, flush=True)
        if "single" in only:
            # four more rounds, alternating which side goes first: the machine's speed drifts by tens of
            # percent over minutes, so the ratio is the median of the rounds' (each pair back to back)
            rounds = {"current": [res["single"]["current"]["per_solve_s"]],
                      "baseline": [res["single"]["baseline"]["per_solve_s"]]}
            for k in range(SINGLE_ROUNDS - 1):
                for side in (("baseline", "current") if k % 2 == 0 else ("current", "baseline")):
                    dt, p = run([py, "-c", SINGLE], sides[side], tmp)
                    rounds[side].append(json.loads(p.stdout.strip().splitlines()[-1])["per_solve_s"])
            ratios = [b / c for b, c in zip(rounds["baseline"], rounds["current"])]
            for side in ("current", "baseline"):
                res["single"][side]["per_solve_s"] = sorted(rounds[side])[len(rounds[side]) // 2]
                res["single"][side]["rounds_s"] = rounds[side]
            res["single"]["round_ratios"] = ratios
            res["single"]["ratio"] = sorted(ratios)[len(ratios) // 2]
        if "failing" in only:
            res["failing"]["slowest"] = {s: max(v[0] for v in res["failing"][s].values())
                                         for s in ("baseline", "current")}
        if "census" in only:
            dt, p = run([py, "-c", CENSUS], HERE, tmp)
            lib = json.loads(p.stdout.strip().splitlines()[-1]) if p.returncode == 0 else p.stderr[-500:]
            # the same census in NumPy (the compiled trajectories off), in the same run
            dt, p = run([py, "-c", CENSUS, "--no-fifteen"], HERE, tmp, extra_env={"BVP_CHUTE_JIT": "0"})
            lib_np = json.loads(p.stdout.strip().splitlines()[-1]) if p.returncode == 0 else p.stderr[-500:]
            # end to end, E2E_RUNS of each, alternating (each pair back to back); the medians
            cur, base_all, one_proc = [], [], []
            census_cmd = [py, "-m", "bvp_chute", "census", "fig9", "--holdup", "0.1:20", "--out"]
            for k in range(E2E_RUNS):
                cur.append(run(census_cmd + [f"cen{k}"], HERE, tmp)[0])
                base_all.append(run([py, "-m", "bvp_chute", "solve", "fig9", "--all", "--out", f"all{k}"],
                                    sides["baseline"], tmp)[0])
                # the picture drawn in the command's own process (no painter, bvp_chute.io.painter)
                one_proc.append(run(census_cmd + [f"one{k}"], HERE, tmp, extra_env={"BVP_CHUTE_PAINTER": "0"})[0])
            pairs = [b / c for b, c in zip(base_all, cur)]
            res["census"] = dict(library=lib, library_numpy=lib_np, cli_census_s=sorted(cur)[E2E_RUNS // 2],
                                 baseline_solve_all_s=sorted(base_all)[E2E_RUNS // 2], cli_census_all_s=cur,
                                 baseline_solve_all_all_s=base_all, pair_ratios=pairs,
                                 cli_census_one_process_s=sorted(one_proc)[E2E_RUNS // 2],
                                 cli_census_one_process_all_s=one_proc)
            res["census"]["ratio"] = res["census"]["baseline_solve_all_s"] / res["census"]["cli_census_s"]
            print("census", res["census"], flush=True)
        if "existence" in only:
            quick = ["--quick"] if args.quick else []
            r, out = {}, {}
            for side, jobs in (("current", 1), ("baseline", 1), ("current --jobs 2", 2)):
                ck = sides[side.split()[0]]
                extra = ["--jobs", str(jobs)] if jobs > 1 else []
                od = tmp / f"ex_{side.replace(' ', '_')}"
                dt, p = run([py, str(ck / "validation" / "existence_map.py"), "--out", str(od), *quick, *extra],
                            ck, tmp)
                r[side] = dt
                out[side] = (counts(od / "existence_map_fig9.csv"), part_b(od / "existence_map.md")) \
                    if p.returncode == 0 else p.stderr[-500:]
                print("existence", side, dt, flush=True)
            same = out["current"] == out["baseline"] and out["current --jobs 2"] == out["current"]
            diff = [] if same else [(a, b) for a, b in zip(out["baseline"][0], out["current"][0]) if a != b]
            res["existence"] = dict(seconds=r, ratio=r["baseline"] / r["current"],
                                    jobs2_speedup=r["current"] / r["current --jobs 2"], identical_counts=same,
                                    cells=len(out["current"][0]) + 3 * len(part_b_angles(out["current"][1])),
                                    differing_cells=diff)
    outdir = Path(args.out)
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / "benchmark_studies.json").write_text(json.dumps(res, indent=1, default=str))
    missing = [k for k in ("sweep", "single", "failing", "existence", "census") if k not in res]
    if missing:       # --only into a folder that holds no earlier results of the others
        print(f"wrote {outdir / 'benchmark_studies.json'}; no table: it needs every study, and "
              f"{', '.join(missing)} {'has' if len(missing) == 1 else 'have'} no result in {outdir}")
        return
    e, s, f, g, cz = res["existence"], res["sweep"], res["failing"], res["single"], res["census"]
    lines = ["# What the studies cost: this checkout against a baseline, in one run", "",
             f"Generated by `python validation/benchmark_studies.py --baseline ...{' --quick' if args.quick else ''}`.",
             "Wall times of whole commands (subprocesses), baseline and current run one after the other on the "
             f"same machine (load average at the start of the last run: {res['load_average_at_start'][0]:.1f} on "
             f"{os.cpu_count()} cores).", "",
             "| study | baseline (s) | current (s) | speed-up | notes |", "|---|---|---|---|---|",
             f"| sweep of {s['values']} values (fig9, alpha 20.7-21.7) | {s['seconds']['baseline']:.1f} | "
             f"{s['seconds']['current']:.1f} | {s['ratio']:.1f}x | with `--pictures`: "
             f"{s['seconds']['current --pictures']:.1f} s |",
             f"| existence map (fig9 grid + conclusion (i) cells) | {e['seconds']['baseline']:.0f} | "
             f"{e['seconds']['current']:.0f} | {e['ratio']:.1f}x | identical counts: {e['identical_counts']}; "
             f"`--jobs 2`: {e['seconds']['current --jobs 2']:.0f} s ({e['jobs2_speedup']:.2f}x over 1 job) |",
             f"| slowest failing solve (of {len(f['current']) if isinstance(f['current'], dict) else '?'}) | "
             f"{f['slowest']['baseline']:.1f} | {f['slowest']['current']:.1f} | "
             f"{f['slowest']['baseline'] / f['slowest']['current']:.1f}x | default budgets |",
             f"| one cold solve of fig9 (mean of 20) | {g['baseline']['per_solve_s'] * 1e3:.1f} ms | "
             f"{g['current']['per_solve_s'] * 1e3:.1f} ms | {g['ratio']:.2f}x | slip differs by "
             f"{abs(g['current']['slip'] / g['baseline']['slip'] - 1):.1e} (relative)"
             + (f"; medians of {len(g['round_ratios'])} rounds, alternating, the speed-up the median of the "
                f"rounds' ({min(g['round_ratios']):.2f}-{max(g['round_ratios']):.2f}x)" if g.get("round_ratios") else "")
             + " |",
             f"| every state of fig9, holdups 0.1-20: `chute census fig9 --holdup 0.1:20` against the baseline's "
             f"`chute solve fig9 --all` (one holdup) | {cz['baseline_solve_all_s']:.1f} | {cz['cli_census_s']:.1f} | "
             f"{cz['ratio']:.2f}x | end to end; in the library the census of the scene takes "
             f"{cz['library']['scene_s']:.2f} s ({cz['library']['points']} states, folds at "
             + ", ".join(f"{x:.8g}" for x in cz['library']['folds']) + "); 15 angles (16-30 deg), each angle's whole "
             f"solution set: {cz['library']['fifteen_s']:.1f} s; {_runs_note(cz)} |", "",
             _compiled_line(cz), "",
             "Failing solves (s, status):", "", "| scene | baseline | current |", "|---|---|---|"]
    for k in f["current"]:
        b, c = f["baseline"][k], f["current"][k]
        lines.append(f"| {k} | {b[0]:.1f} ({b[1]}) | {c[0]:.1f} ({c[1]}) |")
    if e["differing_cells"]:
        lines += ["", "Cells whose counts differ (baseline, current): " + "; ".join(map(str, e["differing_cells"]))]
    (outdir / "benchmark_studies.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def _runs_note(cz) -> str:
    """How the end-to-end times were taken (older result files hold medians of three runs only)."""
    pairs = cz.get("pair_ratios")
    if not pairs:
        return "medians of three runs each"
    one = cz.get("cli_census_one_process_s")
    one = (f"; with the picture drawn in the command's own process (`BVP_CHUTE_PAINTER=0`, no second process) "
           f"{one:.2f} s, {cz['baseline_solve_all_s'] / one:.2f}x" if one else "")
    lib = cz["library"].get("scene_s_all") or []
    return (f"the picture drawn by a painter process beside the census; medians of {len(pairs)} runs each, "
            f"alternating; the ratio of each back-to-back pair {min(pairs):.2f}-{max(pairs):.2f}x{one}"
            + (f"; the library census is the median of {len(lib)} calls ({min(lib):.3f}-{max(lib):.3f} s)"
               if lib else ""))


def _compiled_line(cz) -> str:
    """The compiled trajectories against NumPy, the same census in the same run."""
    lib, lnp = cz.get("library"), cz.get("library_numpy")
    if not (isinstance(lib, dict) and isinstance(lnp, dict)):
        return "The census in NumPy (BVP_CHUTE_JIT=0) was not measured in this run."
    if not lib.get("compiled"):
        return "The compiled trajectories were not available in this run (numba not installed)."
    return (f"The census of figure 9's scene with the compiled trajectories (bvp_chute.solve.jit) takes "
            f"{lib['scene_s']:.3f} s, in NumPy (BVP_CHUTE_JIT=0) {lnp['scene_s']:.3f} s: "
            f"{lnp['scene_s'] / lib['scene_s']:.1f}x, the same {lib['points']} points "
            f"({'same count' if lib['points'] == lnp['points'] else 'counts differ: ' + str(lnp['points'])}).")


def part_b_angles(lines):
    return lines[0].split("|")[2:-1] if lines else []


if __name__ == "__main__":
    main()
