"""§7 of the report: the named readings of the printed wall terms (:mod:`symbolic.readings`) and
the wall coefficients G2 and the slip coefficient under every combination of the open switches.

The profile-level effect of each reading (numeric solves) is not part of this report: it is a
runtime study, reported in ``validation/README.md``.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .. import closures as Cl
from .. import constitutive as C
from .. import readings as Rd
from .. import system as Sy
from .. import wall as Wl
from .checks import L, fnum, tf
from .doc import Doc, Results
from .shared import WALL_CASES, chi, mu, nu, r, red, z

NU_SAMPLES = (0.1, 0.4, 0.6, 0.64)
SWITCH_COMBOS = [dict(b_reading=br, b_length=bl, g2_prefactor=gp)
                 for br in ("inverse", "linear", "sqrt2_up") for bl in ("d", "sigma")
                 for gp in ("sigma0_over_d", "sigma0_over_sigma")]


@lru_cache(maxsize=None)
def _numeric_pieces():
    rd = red()
    chi_e = Cl.chi_of("ma_ahmadi")
    fchi = sp.lambdify((nu, z), chi_e)
    fF0 = sp.lambdify((nu, chi, r, mu), rd.F0)
    fF1 = sp.lambdify((nu, chi), rd.F1)
    inputs, outputs = Sy.wall_constants()
    fwc = sp.lambdify(inputs, outputs)
    return fchi, fF0, fF1, fwc


def reading_values(case, o):
    """G2(nu), slip coefficient 1 - 3 nu F0 G2/(2 F1) at NU_SAMPLES, and G1, C_w, for one wall case.

    ``o`` holds the four switches (b_reading, b_length, g2_prefactor, wall_friction).
    """
    fchi, fF0, fF1, fwc = _numeric_pieces()
    lab, dh, sh, rr, rrw, mm, mmw, _ = case
    fw = float(Wl.WALL_FRICTION[o["wall_friction"]])
    st, G1v, Cwv, g2av, g2bv = (float(v) for v in fwc(float(sh), float(dh), float(rrw), float(mmw), fw,
                                                      1.0 if o["g2_prefactor"] == "sigma0_over_d" else 0.0,
                                                      1.0 if o["b_length"] == "d" else 0.0))
    bb0, bb1, bb2 = (float(v) for v in Wl.B_READINGS[o["b_reading"]])
    G2s, slips = [], []
    for nv in NU_SAMPLES:
        c_ = float(fchi(nv, 1 - nv / float(C.NU_M)))
        B_ = bb0 * (1 + bb1 * nv * c_ + bb2 / (nv * c_))
        G2 = g2av + g2bv * B_
        G2s.append(G2)
        slips.append(1 - 3 * nv * float(fF0(nv, c_, float(rr), float(mm))) * G2 / (2 * float(fF1(nv, c_))))
    return dict(G1=G1v, C_w=Cwv, G2=G2s, slip=slips, sin_theta=st)


def _preset_names(combo):
    """Names of the readings whose switches (wall_friction aside) are ``combo``."""
    return [n for n, rd_ in Rd.READINGS.items()
            if all(rd_["switches"][k] == v for k, v in combo.items())]


def section_readings(doc: Doc, R: Results):
    doc.h("7. Readings of the printed wall terms")
    doc.p("Three choices in the wall terms are open in the printed text: the grouping of $B$ in (17), the length "
          "that multiplies $B$ in $(1 + B\\ell)$ ((16) and (46) print $\\sigma/\\sigma_0$, (B14)-(B15) carry "
          "$d\\,B$ and $d/\\sigma_0$), and the prefactor of $G_2$ ((46) prints $\\sigma_0/\\sigma$; the scaling "
          "$\\eta = y/d$ gives $\\sigma_0/d$, §3 above). A fourth, the factor of $\\mu_w$ in the wall "
          "dissipation, is the paper's stated approximation $\\pi/4 \\approx 1$ ((15) against (B24)). "
          "`ModelOptions(reading=...)` names three readings; each switch can also be set on its own, and a switch "
          "set next to a reading overrides it. `derived` is the default.")
    rows = [[f"`{n}`", rd_["kind"]] + [f"`{rd_['switches'][k]}`" for k in Rd.SWITCHES] + [rd_["summary"]]
            for n, rd_ in Rd.READINGS.items()]
    doc.table(["reading", "kind", "b_reading", "b_length", "g2_prefactor", "wall_friction", "what it is"], rows,
              [0.1, 0.09, 0.105, 0.095, 0.13, 0.13, 0.35])
    R["readings_table"] = {n: dict(rd_["switches"]) for n, rd_ in Rd.READINGS.items()}
    doc.p("Why `derived` decides as it does: the `inverse` grouping is the only one with the kinetic form "
          "$B \\propto 1/(\\nu\\chi)$, and its dilute limit $B\\nu\\chi \\to 5\\pi/(96\\sqrt2)$ is exactly what "
          f"matching (B14) to the Chapman-Enskog viscosity gives ({tf(R['B']['inverse_is_ce'])}, §3); the "
          "`linear` grouping instead grows like $\\chi$ near packing, which turns the slip coefficient negative "
          "(tables below). (B14) carries $d\\,B$, so $B$ multiplies $d/\\sigma_0$. The prefactor "
          "$\\sigma_0/d$ follows from $\\eta = y/d$. `printed` keeps every wall term as printed except the "
          "misprints no reading can use, each impossible or inconsistent:")
    doc.table(["printed form not used", "why, and what is used instead"],
              [[eq_, why] for eq_, why in Rd.UNREADABLE_MISPRINTS], [0.25, 0.7])
    doc.p("`paper_fit` is a calibration, not a derivation: it is the combination whose dense state of figure 10 "
          "meets the paper's stated pair (H/d, mean $\\nu$) = (14, 0.444) with H taken at $\\nu = 10^{-3}$, one "
          "datum (`validation/readings_vs_paper_pairs.py`). Which of the paper's cases each reading reproduces is "
          "in `validation/README.md`.")
    doc.p("Wall cases (with the $r$, $r_w$, $\\mu$, $\\mu_w$ of a figure that uses them; $\\chi$ of (6)): "
          + "; ".join(f"{c[0]}: $\\hat d = {L(c[1])}$, $\\hat s = {L(c[2])}$, $r = {fnum(c[3])}$, "
                      f"$r_w = {fnum(c[4])}$, $\\mu = \\mu_w = {fnum(c[5])}$ ({c[7]})" for c in WALL_CASES)
          + ". Every combination of the three open switches (with `wall_friction = 'paper'`); the named readings "
            "are marked. The slip coefficient $1 - 3\\nu F_0G_2/(2F_1)$ multiplies $2w_w\\tan\\alpha/(3G_1)$ "
            "in (49); where it is negative a stationary wall would drive the material up the slope.")
    table_vals = {}
    derived = Rd.READINGS["derived"]["switches"]
    for case in WALL_CASES:
        rows = []
        base = reading_values(case, derived)
        for combo in SWITCH_COMBOS:
            o = {**combo, "wall_friction": "paper"}
            vals = reading_values(case, o)
            key = "/".join(combo.values())
            table_vals[(case[0], key)] = vals
            names = _preset_names(combo)
            rel = max(abs(a_ - b_) / abs(b_) for a_, b_ in zip(vals["slip"], base["slip"]))
            rows.append([f"`{key}`" + (f" (`{'`, `'.join(names)}`)" if names else "")]
                        + [f"${fnum(g, 4)}$" for g in vals["G2"]] + [f"${fnum(s_, 4)}$" for s_ in vals["slip"]]
                        + [f"${fnum(rel, 3)}$"])
        lab = case[0]
        doc.h(f"Case {lab}: $\\hat d = {L(case[1])}$, $\\hat s = {fnum(case[2])}$; $\\sin\\theta = "
              f"{fnum(base['sin_theta'])}$, $G_1 = {fnum(base['G1'])}$", 4)
        doc.table(["switches (B grouping/length/G2 prefactor)"] + [f"G2 at nu={v}" for v in NU_SAMPLES]
                  + [f"slip coef. at nu={v}" for v in NU_SAMPLES] + ["max rel. change from derived"], rows,
                  [0.18] + [0.085] * 8 + [0.07])
        neg = sorted({key for (c_, key), vv in table_vals.items() if c_ == lab and min(vv["slip"]) < 0})
        doc.p(f"Negative slip coefficient at a sampled $\\nu$ in case {lab}: "
              + (", ".join(neg) if neg else "none") + ".")
    R["negative_slip"] = {c[0]: sorted({key for (c_, key), vv in table_vals.items() if c_ == c[0]
                                        and min(vv["slip"]) < 0}) for c in WALL_CASES}
    rows = []
    for case in WALL_CASES:
        a_ = reading_values(case, {**derived, "wall_friction": "paper"})["C_w"]
        b_ = reading_values(case, {**derived, "wall_friction": "appendix_b"})["C_w"]
        rows.append([case[0], f"${fnum(a_)}$", f"${fnum(b_)}$", f"${fnum(b_ / a_)}$"])
    doc.p("`wall_friction` changes only $C_w$ (48):")
    doc.table(["case", "C_w, paper (2 mu_w)", "C_w, appendix_b ((pi/2) mu_w)", "ratio"], rows)
    R["readings"] = table_vals
    doc.p("These tables compare the wall coefficients only; this report solves nothing numerically. The "
          "profile-level effect of each reading (how far it moves the slip and surface velocities, the flow rate, "
          "the depth and the mean $\\nu$ of representative states, and which states converge at all) is computed "
          "by the numeric package: every combination of the switches on representative states by "
          "`bvp_chute.studies.sensitivity.readings_sensitivity`, and each switch of a reading flipped alone, "
          "figure by figure, in `validation/REPORT.md` (its column 'erratum choices move H or slip by'; "
          "`validation/README.md` describes how it is produced).")
