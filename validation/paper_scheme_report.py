"""What the paper's §5 scheme converges to, printed and derived, with numbers.

    python validation/paper_scheme_report.py [--out DIR]

writes DIR/paper_scheme_report.md (and .json); DIR is out/validation by default, and
``--out validation/results`` updates the committed report.  Sections:

A. (62) as printed, closed at the free surface with nu_n = 0 (closure="surface"), with
   the derived and the printed sign, started from the converged state of the
   holdup-fixed scheme (the most favourable start there is).
B. The holdup-fixed scheme (closure="holdup", N(0) = m cos alpha) from its own analytic
   guesses, against collocation.
C. The dense steady states (collocation's answer for fig9, fig10 "dense"), used as the
   start of the holdup-fixed scheme: whether the 1e-4 stopping rule fires, the residual
   when it does, and where the iteration goes when continued.
D. What each printed form of §5 does, one at a time (fig10, dilute state).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bvp_chute import solve  # noqa: E402
from bvp_chute.studies.paper_scheme import PRINTABLE, PaperOptions, Model, solve_paper  # noqa: E402
from bvp_chute.solve.problem import Problem  # noqa: E402
from bvp_chute.model.scenes import BUILTIN  # noqa: E402


def f(x, d=4):
    return f"{x:.{d}g}" if isinstance(x, (float, int, np.floating)) and math.isfinite(x) else str(x)


def section_a(lines, data):
    lines += ["## A. (62) with nu_n = 0 at the top node (closure = surface)", ""]
    for name in ("fig9", "fig10"):
        base = solve_paper(BUILTIN[name], PaperOptions(), guess="dilute")
        P = Problem.from_scene(BUILTIN[name])
        M = Model(P)
        h = np.diff(base.eta)
        F00 = float(M.coef(np.array([0.0]))["F0"][0])
        w_crit = math.sqrt(P.cos_a * h[-1] / (2 * F00))
        lines += [f"### {name}: start = converged holdup-fixed state (holdup {f(base.holdup)}, "
                  f"H = {f(base.height)}, n = 150)", "",
                  f"A nontrivial root nu_(n-1) > 0 of (62) needs w_(n-1)^2 < cos(a) h_(n-1)/(2 F0(nu)) "
                  f"<= cos(a) h_(n-1)/(2 F0(0)): w_(n-1) < {f(w_crit)}; the start has w_(n-1) = "
                  f"{f(base.w[-2])}. With nu_(n-1) = 0 the same holds at n-2, and so on down to the wall.", "",
                  "| (62) sign | Theta | status | iterations | holdup after k = 1, 2, 3, 5, last | "
                  "residual at k = 1, last | change (stopping-rule quantity) k = 1, last |",
                  "|---|---|---|---|---|---|---|"]
        for pr in (frozenset(), frozenset({"51"})):
            for th in (1.0, 0.7, 0.3):
                r = solve_paper(BUILTIN[name], PaperOptions(closure="surface", theta_w=th, theta_v=th,
                                                             height=base.height, printed=pr, max_iter=300),
                                guess=base)
                hh = r.history["holdup"]
                pick = [hh[i] for i in (0, 1, 2, 4) if i < hh.size] + [hh[-1]]
                lines.append(f"| {'printed (-)' if pr else 'derived (+)'} | {th:g} | {r.status} | {r.iterations} | "
                             f"{', '.join(f(x, 3) for x in pick)} | {f(r.history['residual'][0], 3)}, "
                             f"{f(r.history['residual'][-1], 3)} | {f(r.history['change'][0], 3)}, "
                             f"{f(r.history['change'][-1], 3)} |")
                data.setdefault("A", []).append(dict(scene=name, printed=sorted(pr), theta=th, status=r.status,
                                                     iterations=r.iterations, holdup=hh.tolist(),
                                                     residual=r.history["residual"].tolist()))
        lines.append("")


def section_b(lines, data):
    lines += ["## B. Holdup fixed, N(0) = m cos(alpha) (closure = holdup), n = 150, Theta = 0.7, tol 1e-4", "",
              "| scene | guess | status | iterations | s | holdup | residual | slip (coll.) | surface u (coll.) | "
              "flow (coll.) | wall nu (coll.) | wall w (coll.) |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("fig9", "fig10"):
        for g in ("dilute", "dense"):
            r = solve_paper(BUILTIN[name], PaperOptions(), guess=g)
            c = solve(BUILTIN[name], guess="dilute")
            hh = r.history["holdup"]
            lines.append(f"| {name} | {g} | {r.status} | {r.iterations} | {r.wall_time_s:.2f} | {f(hh[-1])} "
                         f"(drift {f(abs(hh[-1] - r.holdup_target) / r.holdup_target, 2)}) | {f(r.residual, 2)} | "
                         + " | ".join(f"{f(getattr(r, k), 6)} ({f(getattr(c, k), 6)})" for k in
                                      ("slip_velocity", "surface_velocity", "flow_rate", "wall_nu", "wall_w")) + " |")
            data.setdefault("B", []).append(dict(scene=name, guess=g, status=r.status, iterations=r.iterations,
                                                 summary=r.summary()))
    lines += ["", "Collocation column: the dilute steady state (`solve(scene, guess='dilute')`). "
              "Starting from the 'dense' analytic guess the scheme also ends on the dilute state, "
              "or fails (see C).", ""]


def section_c(lines, data):
    lines += ["## C. Dense steady states as start (holdup fixed, n = 150)", "",
              "Started from the collocation solution itself. 'rule met' is the first iteration at which "
              "the paper's stopping rule (relative change < 1e-4) holds; the run is then continued "
              "(tol = 0) for up to 800 iterations.", "",
              "| scene | Theta | rule met at k | residual then | residual k = 50, 100, 200 | slip at start, rule, end "
              "| holdup on grid at end | end | growth of residual per iteration | mu = 1 + (g-1)/Theta |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for name, g in (("fig9", None), ("fig10", "dense")):
        c = solve(BUILTIN[name], guess=g)
        for th in (0.7, 0.3, 0.1):
            r = solve_paper(BUILTIN[name], PaperOptions(theta_w=th, theta_v=th, tol=0.0 + 1e-300, max_iter=800),
                            guess=c)
            ch, res, hold, sl = (r.history[k] for k in ("change", "residual", "holdup", "slip"))
            met = np.nonzero(ch < 1e-4)[0]
            k_met = int(met[0]) + 1 if met.size else None
            # growth rate of the residual over the phase where it is between 1e-4 and 1e-1
            sel = np.nonzero((res > 2e-4) & (res < 1e-1))[0]
            if sel.size > 3:
                gfac = math.exp(np.polyfit(sel, np.log(res[sel]), 1)[0])
                mu = 1 + (gfac - 1) / th
            else:
                gfac = mu = math.nan
            pick = ", ".join(f(res[i], 2) if i < res.size else "-" for i in (49, 99, 199))
            lines.append(f"| {name} | {th:g} | {k_met} | {f(res[k_met - 1], 2) if k_met else '-'} | {pick} | "
                         f"{f(c.slip_velocity)}, {f(sl[k_met - 1]) if k_met else '-'}, {f(sl[-1])} | {f(hold[-1], 3)} | "
                         f"{r.status} (k = {r.iterations}) | {f(gfac)} | {f(mu)} |")
            data.setdefault("C", []).append(dict(scene=name, theta=th, rule_met=k_met, status=r.status,
                                                 residual=res.tolist(), holdup=hold.tolist(), slip=sl.tolist()))
    lines.append("")


def section_d(lines, data):
    lines += ["## D. Printed forms, one at a time (fig10, dilute state, holdup fixed, n = 150)", "",
              "| printed | what | status | iterations | slip | surface u | flow | wall nu | wall w |",
              "|---|---|---|---|---|---|---|---|---|"]
    for key in [None] + [k for k in PRINTABLE if k != "51"]:
        pr = frozenset() if key is None else frozenset({key})
        r = solve_paper(BUILTIN["fig10"], PaperOptions(printed=pr), guess="dilute")
        lines.append(f"| {key or '(none: derived)'} | {PRINTABLE.get(key, 'derived forms')} | {r.status} | {r.iterations} | "
                     + " | ".join(f(getattr(r, k), 5) for k in ("slip_velocity", "surface_velocity", "flow_rate",
                                                                  "wall_nu", "wall_w")) + " |")
        data.setdefault("D", []).append(dict(printed=key, status=r.status, summary=r.summary()))
    lines.append("")


FINDINGS = """## Findings

1. **(62) with nu_n = 0 has only the trivial solution in practice** (section A).  At the
   top node (62) reads nu_(n-1) [F0(nu_(n-1)) w_(n-1)^2 - cos(a) h_(n-1)/2] = 0, so a root
   nu_(n-1) > 0 needs w_(n-1) below 0.11 (fig9) / 0.096 (fig10) at n = 150, and this bound
   goes to 0 like 1/n (h_(n-1) = O(n^-2)); the converged flows have w_(n-1) = 2.9 / 2.25.
   So nu_(n-1) = 0, then nu_(n-2) = 0, ... down to the wall: one Newton sweep from the best
   possible start (the converged flow itself) gives holdup 1e-22 / 1e-14, i.e. nu = 0.
   With under-relaxation Theta_v the holdup decays geometrically, (1 - Theta_v)^k
   (2.461 -> 0.738 -> 0.221 -> ... at Theta = 0.7), the relative change stays at
   Theta/(1 - Theta) (2.33 or 0.43), so the 1e-4 rule never fires; the drift is to "no
   material" (nu -> 0 with w finite), the discrete analogue of the continuum result
   (N = 0 at a finite height forces N = 0 everywhere).  With the printed minus sign
   of (51)/(62) there is no positive root at all and the outcome is the same.  Nor can
   the scheme settle on the trivial state: with Theta = 1 and the collapse check off,
   the next w solve (N = 0, pure conduction) gives w < 0 at iteration 2 on both
   scenes (min w -4e-9 and -0.18), so the run ends "failed", never "converged".
   Rescaling nu to the holdup after each Newton sweep cannot help: the sweep returns
   nu = 0, which has no scale.

2. **What must be added: the holdup.**  Closing (62) at the wall, N(0) = m cos(alpha)
   (i.e. N_j = cos(alpha)[m - trapezoid_0^eta_j nu]) and dropping nu_n = 0 in favour of a
   domain high enough that N_n/N0 <= 1e-9 (H chosen automatically, 1-2 restarts), the
   scheme converges on figures 9 and 10 (section B): 42 and 65 iterations, 0.3-0.5 s,
   holdup kept to 4e-9, residual of the discrete equations 3e-7, and slip, surface
   velocity, flow rate, wall nu and w within 0.5e-4..2.7e-4 of the collocation solution.
   The order of accuracy is 2.00 for n = 50..1600 (paper_scheme_grid_refinement.md).

3. **Only the dilute steady states are reachable; the dense ones are unstable fixed
   points of the §5 iteration** (section C).  Started from collocation's converged dense
   states of fig9 and fig10, the residual grows by a constant factor g per iteration; the
   unrelaxed iteration's multiplier mu = 1 + (g - 1)/Theta is 1.35-1.63 (fig9) and
   1.24-1.40 (fig10), real and > 1, so no under-relaxation Theta in (0, 1] can make them
   converge (relaxation maps mu to 1 - Theta + Theta mu > 1).  The iteration does not
   drift toward a static bed but the other way: w grows without bound (to 1e5), nu -> 0
   and the material is carried above H ("runaway").  **The 1e-4 stopping rule hides
   this**: for fig9 at Theta = 0.1 it fires at iteration 37 with residual 9.4e-5 and a
   slip of 0.6232 (collocation 0.6231) while the iteration is already diverging: residual
   8e-4 at k = 100, 2.5e-2 at k = 200, runaway at k = 443.  A result of the paper's
   scheme is therefore only trustworthy with the discrete residual checked, not the
   relative change.  From the dense analytic guess the scheme runs away (fig9) or fails
   with w < 0 (fig10).

4. **Printed forms** (section D, fig10 dilute): (54) without F0 leaves slip, nu and w
   unchanged (u does not feed back) but lowers the surface velocity by 13 % and the flow
   rate by 11 %; (57)/(58) as printed is not conservative and runs away; (59) with
   + w2/h1 drives w negative (failed); (61) at the surface node changes the slip by
   -29 % and the flow rate by -10 %.

5. **Built-in scenes** (`bvp_chute.crosscheck.crosscheck` on each of the 40, guess
   "dilute" then "dense", 40 s per scene; run on 2026-12-13): collocation finds a flowing
   state for fig9, fig10 (dense and dilute) and 14 scenes with a dense state only
   (fig11-13 at alpha = 16, 17; fig17 r = 0.9; fig18 all three; fig19 all three).  The
   §5 scheme (holdup fixed) agrees with collocation on fig9 and fig10 (dilute states,
   largest scalar difference 2.7e-4 and 1.6e-4) and on none of the 14 dense-only scenes:
   from the dilute guess it runs away (fig18 s = 0.4: not converged in 3000 iterations),
   from the dense guess it fails with w < 0 - as finding 3 predicts.  fig4-fig6 were not
   decided within 40 s (collocation slow there); the other scenes have no flowing state
   in either method.
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/validation",
                    help="output folder (default out/validation; validation/results updates the committed table)")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    lines = ["# What the §5 iterative scheme converges to", "",
             "Generated by `validation/paper_scheme_report.py` (bvp_chute.paper_scheme). "
             "Findings are summarised at the end.", ""]
    data = {}
    section_a(lines, data)
    section_b(lines, data)
    section_c(lines, data)
    section_d(lines, data)
    d = Path(args.out)
    d.mkdir(parents=True, exist_ok=True)
    (d / "paper_scheme_report.json").write_text(json.dumps(data, default=str))
    text = "\n".join(lines) + "\n"
    text += "\n" + FINDINGS
    (d / "paper_scheme_report.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
