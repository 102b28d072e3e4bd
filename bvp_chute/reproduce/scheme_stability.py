"""Which steady states the paper's own iteration (§5) can reach, on the paper's scenes.

``python validation/scheme_stability.py --out validation/results`` writes ``scheme_stability.md`` and
``.json`` (:func:`run`, :func:`markdown`); :func:`section` turns the rows into the lines of the main report.  The study:
every census state (:func:`bvp_chute.solve.census.census`) of figures 9 and 10's scenes, and of every
other figure's distinct parameter set whose census finds a flowing state, under each reading of
``READINGS_STUDIED``; for each, :func:`bvp_chute.studies.scheme_stability.scheme_stability` (the
state as a fixed point of the unrelaxed sweep (ii)-(v) on the scheme's grid, n = 150; the spectral
radius rho of the sweep's Jacobian, its leading eigenvalue, the relaxed radius for Theta in (0, 1]
of (63)-(65)) and :func:`~bvp_chute.studies.scheme_stability.cross_check` (the scheme run from the
state, its residual's factor per iteration against rho).  Every number is computed here, the
findings' included; nothing is copied.
"""
from __future__ import annotations

import math

from ..model import ModelOptions
from ..model.scenes import BUILTIN
from ..solve.census import census
from ..studies.scheme_stability import SchemeStabilityOptions, cross_check, scheme_stability
from ..studies.warned import merged, recording, summary
from .cases import distinct_sets

#: the readings studied: the derivation, everything as printed, the printed wall, the calibration
READINGS_STUDIED = ("derived", "printed", "printed_wall", "paper_fit")
#: the sets always in the study (the paper's own §5 cases); the others only where a state flows
ALWAYS = ("fig9", "fig10")
#: (Theta, start) of the cross-checks: the unrelaxed scheme and solve_paper's default Theta from the
#: census state, and the unrelaxed scheme from the fixed point kicked along lambda_1's eigenvector
CHECKS = ((1.0, "census"), (0.7, "census"), (1.0, "kicked"))
#: Theta values (on the scan's grid) reported in the table
THETAS_SHOWN = (1.0, 0.7, 0.5, 0.3, 0.1)
CHECK_ITERATIONS = 200


def _f(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v


def cases(readings=READINGS_STUDIED) -> list:
    """[(set, scene names, reading, scene, Census)] of the study: ``ALWAYS`` under every reading, every
    other distinct set under a reading where its census has a flowing state."""
    out = []
    for reading in readings:
        for first, names in distinct_sets().items():
            sc = BUILTIN[first].with_(model=ModelOptions.preset(reading))
            c = census(sc)
            if first in ALWAYS or any(st.flowing for st in c.states):
                out.append((first, names, reading, sc, c))
    return out


def row(set_name, names, reading, scene, state, options=None) -> dict:
    """One census state: its numbers, the stability of the scheme there, and the cross-checks."""
    base = dict(set=set_name, scenes=list(names), reading=reading, state_class=state.verdict,
                holdup=float(state.holdup), census_slip=float(state.slip_velocity), w_top=float(state.w_top),
                max_nu=float(state.max_nu))
    try:
        r = scheme_stability(scene, state, options or SchemeStabilityOptions())
    except ValueError as e:                       # no profile to start from, or the scheme cannot run it
        return {**base, "status": "refused", "reason": str(e)}
    d = {**base, **r.summary()}
    d["state_class"] = state.verdict
    d["lambda_1"] = [_f(r.leading_eigenvalue.real), _f(r.leading_eigenvalue.imag)]
    d.pop("leading_eigenvalue", None)
    if r.status != "converged":
        return d
    d["rho_at"] = {f"{t:g}": float(r.rho_theta[round(t * r.options.theta_points) - 1]) for t in THETAS_SHOWN}
    d["naive_rho_at"] = {f"{t:g}": float(r.naive_rho_theta[round(t * r.options.theta_points) - 1])
                         for t in THETAS_SHOWN}
    d["naive_gap"] = float(max(abs(a - b) for a, b in zip(r.rho_theta, r.naive_rho_theta)))
    d["pairs_below_one"] = [[tw, tv] for tw, tv, rho in r.theta_pairs if rho < 1]
    d["pairs_not_below_one"] = [[tw, tv] for tw, tv, rho in r.theta_pairs if not rho < 1]
    d["pairs_min"] = min(([tw, tv, rho] for tw, tv, rho in r.theta_pairs), key=lambda p: p[2])
    checks = []
    for theta, start in CHECKS:
        with recording() as counts:             # the scheme's own runs: counted apart (runaways overflow)
            c = cross_check(r, theta, start=start, iterations=CHECK_ITERATIONS)
        checks.append(dict(theta=theta, start=start, predicted=c.predicted, measured=_f(c.measured),
                           relative_error=_f(c.relative_error), window=list(c.window), status=c.status,
                           distance_to_fixed_point=_f(c.distance_to_fixed_point), warnings=counts))
    d["checks"] = checks
    return d


def run(readings=READINGS_STUDIED, options: SchemeStabilityOptions | None = None) -> dict:
    """The study: {"rows": one per census state, "sets": one per (set, reading) studied, "warnings": those
    raised outside the scheme's runs of the cross-checks (each check has its own "warnings")}."""
    with recording() as counts:
        rows, sets = [], []
        for first, names, reading, sc, c in cases(readings):
            sets.append(dict(set=first, scenes=list(names), reading=reading, states=len(c.states),
                             flowing=sum(st.flowing for st in c.states), certificate=c.certificate))
            rows += [row(first, names, reading, sc, st, options) for st in c.states]
    return {"rows": rows, "sets": sets, "warnings": counts}


# ---------------------------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------------------------
def _g(x, d=4):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{d}g}"


def _lam(d):
    re, im = d.get("lambda_1") or (None, None)
    if re is None:
        return "-"
    return f"{re:+.4f}" if abs(im or 0.0) < 1e-9 * max(abs(re), 1e-300) else f"{re:+.4f} {im:+.4f}i"


def _range(d):
    tr = d.get("theta_range") or []
    if d.get("status") != "converged":
        return "-"
    return ", ".join(f"({a:.4g}, {b:.4g}{']' if b == 1.0 else ')'}" for a, b in tr) or "none"


def _reach(d):
    if d.get("status") != "converged":
        return f"? ({d.get('status')})"
    if d["spectral_radius"] < 1:
        return "yes, unrelaxed"
    return "with Theta in " + _range(d) if d["reachable"] else "no"


def _where(d):
    sh, pk = d["leading_shares"], d["leading_peak_eta"]
    H = d["height"]
    return (f"w {sh['w']:.2f} / nu {sh['nu']:.2f} / slip {sh['slip']:.3f}; peaks at eta/H = "
            f"{pk['w'] / H:.2f} (w), {pk['nu'] / H:.2f} (nu)")


def _check(d, theta, start):
    for c in d.get("checks") or []:
        if c["theta"] == theta and c["start"] == start:
            return c
    return None


def _check_text(c):
    if c is None:
        return "-"
    if c["measured"] is None:
        return f"{c['predicted']:.4f} / - ({c['status']})"
    return f"{c['predicted']:.4f} / {c['measured']:.4f} ({c['relative_error']:+.1e})"


def table(rows) -> list:
    """The markdown table of the rows (one line a state)."""
    L = ["| set | reading | class | max nu | slip | w_top | rho (Theta = 1) | lambda_1 | reachable | rho at Theta = "
         + ", ".join(f"{t:g}" for t in THETAS_SHOWN) + " | best Theta (rho) |", "|---" * 11 + "|"]
    for d in rows:
        head = (f"| {d['set']} | `{d['reading']}` | {d['state_class']} | {_g(d['max_nu'], 3)} | "
                f"{_g(d['census_slip'])} | {_g(d['w_top'])} |")
        if d.get("status") != "converged":
            L.append(head + f" - | - | ? ({d.get('status')}) | - | - |")
            continue
        L.append(head + f" {d['spectral_radius']:.4f} | {_lam(d)} | {_reach(d)} | "
                 + ", ".join(f"{d['rho_at'][f'{t:g}']:.4f}" for t in THETAS_SHOWN)
                 + f" | {d['best_theta']:.2f} ({d['best_rho']:.3f}) |")
    return L


def _summary(rows) -> dict:
    ok = [d for d in rows if d.get("status") == "converged"]
    return dict(
        ok=ok, failed=[d for d in rows if d.get("status") != "converged"],
        unrelaxed=[d for d in ok if d["spectral_radius"] < 1],
        relaxed=[d for d in ok if d["spectral_radius"] >= 1 and d["reachable"]],
        never=[d for d in ok if not d["reachable"]])


def _span(ds, key):
    vals = [d[key] for d in ds]
    return f"{min(vals):.3g}..{max(vals):.3g}" if vals else "-"


def _names(ds):
    return "; ".join(f"{d['set']} `{d['reading']}` {d['state_class']} (slip {_g(d['census_slip'])})"
                     for d in ds) or "none"


def findings(rows) -> list:
    """The findings, in words, every number from ``rows``."""
    s = _summary(rows)
    ok, never, relaxed, unrelaxed = s["ok"], s["never"], s["relaxed"], s["unrelaxed"]
    L = [f"1. **{len(rows)} census states, {len(ok)} converged as fixed points of the scheme** (n = 150)"
         + (f"; not converged: {_names(s['failed'])}" if s["failed"] else "") + ". "
         f"Reached by the unrelaxed scheme (rho < 1 at Theta = 1): {len(unrelaxed)} ({_names(unrelaxed)}). "
         f"Reached only with under-relaxation: {len(relaxed)}. Reached by no Theta in (0, 1]: {len(never)}."]
    if relaxed:
        lam = [d["lambda_1"] for d in relaxed]
        real_neg = all(abs(im) < 1e-9 * abs(re) and re < -1 for re, im in lam)
        L.append(f"2. **Reached only with relaxation** ({_names(relaxed)}): rho at Theta = 1 is "
                 + ", ".join(f"{d['spectral_radius']:.4f}" for d in relaxed)
                 + (", every lambda_1 real and below -1: the unrelaxed scheme overshoots and alternates"
                    if real_neg else "") + ". Theta reaches them in "
                 + "; ".join(f"{d['set']} `{d['reading']}`: {_range(d)}" for d in relaxed)
                 + "; the smallest rho, at Theta = "
                 + ", ".join(f"{d['best_theta']:.2f} ({d['best_rho']:.3f})" for d in relaxed) + ".")
    if never:
        lam = [d["lambda_1"] for d in never]
        real_pos = all(abs(im) < 1e-9 * abs(re) and re > 1 for re, im in lam)
        rates = [d["small_theta_rate"] for d in never]
        L.append(f"3. **Reached by no Theta** ({_names(never)}): lambda_1 = "
                 + ", ".join(_lam(d) for d in never)
                 + (" (real, > 1: a monotone drift away)" if real_pos else "")
                 + f"; rho(Theta) > 1 on the whole scan and on every (Theta_w, Theta_v) pair of the grid, "
                 f"and the small-Theta rate max Re(kappa) is {min(rates):.3g}..{max(rates):.3g} > 0, so that "
                 "rho(Theta) = 1 + Theta max Re(kappa) + ... stays above 1 as Theta -> 0: under-relaxation only "
                 "slows the drift.  Their eigenvectors: "
                 + "; ".join(f"{d['set']} `{d['reading']}` {_where(d)}" for d in never) + ".")
    if ok:
        gaps = [d["naive_gap"] for d in ok]
        L.append(f"4. **The relaxed radius is not 1 - Theta + Theta lambda.**  u does not feed back (it enters "
                 "none of (ii)-(iv)), so its n eigenvalues are 0 and the study is on (w, nu, u_w); but (iii) takes "
                 "the relaxed w of the same sweep and (iv) the relaxed nu, and the radius of the sequential sweep "
                 f"differs from the simultaneous formula by up to {max(gaps):.3g} (median "
                 f"{sorted(gaps)[len(gaps) // 2]:.3g}) over the Theta scan.")
        cks = [(d, c) for d in ok for c in d["checks"] if c["measured"] is not None]
        kicked = [abs(c["relative_error"]) for d, c in cks if c["start"] == "kicked"]
        cen = [abs(c["relative_error"]) for d, c in cks if c["start"] == "census"]
        L.append("5. **The prediction against the iterated scheme** (`solve_paper` on the fixed point's grid, "
                 "the stopping rule off): the residual's factor per iteration against rho, "
                 + (f"from the fixed point kicked along lambda_1's eigenvector: within {max(kicked):.1e} "
                    f"({len(kicked)} runs); " if kicked else "")
                 + (f"from the census state itself: within {max(cen):.1e} ({len(cen)} runs; the transient "
                    "of the other modes and the nonlinear drift of a start O(n^-2) away)." if cen else "")
                 + (f" Fits not possible (the residual never in the band): "
                    f"{sum(1 for d in ok for c in d['checks'] if c['measured'] is None)} runs." if any(
                        c["measured"] is None for d in ok for c in d["checks"]) else ""))
        reach = [d for d in ok if d["reachable"]]
        at07 = [d for d in reach if d["rho_at"]["0.7"] < 1]
        L.append(f"6. **Dense and dilute.**  Max nu of the states reached by some Theta: {_span(reach, 'max_nu')}; "
                 f"of those reached by none: {_span(never, 'max_nu')}.  Of the {len(reach)} reachable states, "
                 "solve_paper's default "
                 f"Theta = 0.7 reaches {len(at07)}"
                 + (f" (rho(0.7) = {_span([{'r': d['rho_at']['0.7']} for d in at07], 'r')})" if at07 else "") + ".")
        dist = [d["distance_to_census_state"] for d in ok]
        L.append(f"7. **Fixed point and census state**: the scheme's fixed point at n = 150 lies within "
                 f"{min(dist):.2g}..{max(dist):.2g} (largest relative difference in w, nu, u) of the census state, "
                 "its O(n^-2) discretisation error; fixed-point residual below "
                 f"{max(d['fixed_point_residual'] for d in ok):.1g}, the scheme's own residual below "
                 f"{max(d['scheme_residual'] for d in ok):.1g}.")
    return L


def markdown(r: dict) -> str:
    """The written report of :func:`run`."""
    rows = r["rows"]
    L = ["# Stability of the paper's iteration (§5) at every census state", "",
         "Generated by `python validation/scheme_stability.py --out validation/results` "
         "(bvp_chute.reproduce.scheme_stability, "
         "bvp_chute.studies.scheme_stability).  One sweep of steps (ii)-(v) of §5 with the under-relaxation "
         "(63)-(65) is a map Phi_Theta of the grid state (w, nu, u, u_w); each census state is converged as a fixed "
         "point of Phi_1 on the grid the scheme chooses for its holdup (n = 150) by Newton on x - Phi_1(x), and "
         "the spectral radius rho of dPhi_Theta/dx decides whether the scheme started near it comes back "
         "(rho < 1) or leaves (rho > 1).  Theta = Theta_w = Theta_v unless said otherwise.", "",
         "## Findings", ""] + findings(rows)
    empty = [x for x in r["sets"] if not x["states"]]
    if empty:
        L += ["", "No census state at all (nothing for the scheme to reach): "
              + "; ".join(f"{x['set']} `{x['reading']}`" for x in empty) + " (certificates in the last table)."]
    L += ["", "## Every state", ""] + table(rows)
    L += ["", "Reachable: 'yes, unrelaxed' where rho < 1 at Theta = 1; 'with Theta in ...' where only "
          "under-relaxation gives rho < 1 (the intervals of the 50-point scan, ends bisected to 1e-5; "
          "a lower end 0 backed by a negative small-Theta rate); 'no' where no Theta in (0, 1] and no "
          "(Theta_w, Theta_v) of the grid does.", ""]
    by_set = {}
    for d in rows:
        by_set.setdefault(d["set"], []).append(d)
    for name, ds in by_set.items():
        L += [f"## {name} ({', '.join(ds[0]['scenes'])})", ""]
        for d in ds:
            head = (f"* `{d['reading']}`, {d['state_class']} (holdup {_g(d['holdup'])}, slip {_g(d['census_slip'])}, "
                    f"w_top {_g(d['w_top'])}, max nu {_g(d['max_nu'], 3)}): ")
            if d.get("status") != "converged":
                L.append(head + f"{d.get('status')}: {d.get('reason')}")
                continue
            yes, no = d["pairs_below_one"], d["pairs_not_below_one"]
            if not no or not yes:
                pairs = f"{len(yes)} of {len(yes) + len(no)}"
            elif len(no) <= len(yes):
                pairs = (f"{len(yes)} of {len(yes) + len(no)} (all but "
                         + ", ".join(f"({a:g}, {b:g})" for a, b in no) + ")")
            else:
                pairs = f"{len(yes)} of {len(yes) + len(no)}: " + ", ".join(f"({a:g}, {b:g})" for a, b in yes)
            pm = d["pairs_min"]
            L.append(head + f"H = {d['height']:.4g}, fixed point within {d['distance_to_census_state']:.2g} of the "
                     f"census state (slip {d['slip_difference']:+.1e}), residual {d['fixed_point_residual']:.1g}; "
                     f"rho = {d['spectral_radius']:.5f}, lambda_1 = {_lam(d)} (Jacobian at steps 1e-5, 1e-4: "
                     f"{d['jacobian_step_difference']:.1g} apart, lambda_1 {d['eigenvalue_step_difference']:.1g}); "
                     f"its eigenvector: {_where(d)}; small-Theta rate {d['small_theta_rate']:+.4f}; "
                     f"Theta range {_range(d)}; rho(Theta) at "
                     + ", ".join(f"{t} {v:.4f} (simultaneous formula {d['naive_rho_at'][t]:.4f})"
                                 for t, v in d["rho_at"].items())
                     + f"; (Theta_w, Theta_v) pairs of the grid with rho < 1: {pairs} (smallest rho {pm[2]:.4f} at "
                     f"({pm[0]:g}, {pm[1]:g})); scheme run: "
                     + "; ".join(f"Theta {c['theta']:g} from the {c['start']} state: predicted/measured "
                                 + _check_text(c) + f", window {c['window'] or '-'}, {c['status']}, distance "
                                 f"{_g(c['distance_to_fixed_point'], 2)} at the end" for c in d["checks"]) + ".")
        L.append("")
    inside = merged(*(c.get("warnings") for d in rows for c in d.get("checks") or []))
    L += ["Warnings raised inside the scheme's own runs (the cross-checks; where it runs away, nu underflows "
          "and the coefficients overflow): " + summary(inside) + ".", ""]
    L += ["## The sets studied", "", "Figures 9 and 10 under every reading; the other figures' distinct parameter sets "
          "where the census finds a flowing state.", "",
          "| set | reading | census states | flowing | census certificate (where it found none) |", "|---" * 5 + "|"]
    L += [f"| {s['set']} | `{s['reading']}` | {s['states']} | {s['flowing']} | "
          + (s["certificate"].replace("|", chr(92) + "|") if not s["states"] else "-") + " |" for s in r["sets"]]
    return "\n".join(L) + "\n"


def section(rows) -> list:
    """The main report's lines on the scheme's stability, from the rows of :func:`run`."""
    s = _summary(rows)
    L = ["Which steady states the paper's own iteration (§5) can reach: each census state converged as a fixed point "
         "of one sweep (ii)-(v) on the scheme's grid (n = 150), and the spectral radius rho of the sweep's Jacobian "
         "there, unrelaxed and with the under-relaxation Theta = Theta_w = Theta_v of (63)-(65) "
         "(`validation/results/scheme_stability.md`, `python validation/scheme_stability.py`).", ""]
    L += table(rows)
    L += ["", f"Of {len(rows)} states, {len(s['unrelaxed'])} are reached by the unrelaxed scheme, "
          f"{len(s['relaxed'])} only with under-relaxation (" + "; ".join(
              f"{d['set']} `{d['reading']}`: Theta in {_range(d)}" for d in s["relaxed"]) + f"), "
          f"{len(s['never'])} by no Theta in (0, 1] (" + ", ".join(
              f"{d['set']} `{d['reading']}` {d['state_class']}, lambda_1 = {_lam(d)}" for d in s["never"]) + ")"
          + (f"; {len(s['failed'])} not converged as fixed points" if s["failed"] else "") + "."]
    return L


__all__ = ["ALWAYS", "CHECKS", "READINGS_STUDIED", "cases", "findings", "markdown", "row", "run", "section", "table"]
