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
          "`ModelOptions(reading=...)` names four readings; each switch can also be set on its own, and a switch "
          "set next to a reading overrides it. `derived` is the default. A reading also names the printed forms of "
          "the bulk and of the wall's energy flux it takes (the form switches of the subsections below; the "
          "others derived): `printed` takes every one.")
    rows = [[f"`{n}`", rd_["kind"]] + [f"`{rd_['switches'][k]}`" for k in Rd.SWITCHES]
            + [", ".join(f"`{k}` = `{v}`" for k, v in rd_["forms"].items()) or "all derived"] + [rd_["summary"]]
            for n, rd_ in Rd.READINGS.items()]
    doc.table(["reading", "kind", "b_reading", "b_length", "g2_prefactor", "wall_friction", "forms", "what it is"],
              rows, [0.08, 0.08, 0.09, 0.08, 0.11, 0.1, 0.16, 0.3])
    R["readings_table"] = {n: dict(rd_["switches"]) for n, rd_ in Rd.READINGS.items()}
    doc.p("Why `derived` decides as it does: the `inverse` grouping is the only one with the kinetic form "
          "$B \\propto 1/(\\nu\\chi)$, and its dilute limit $B\\nu\\chi \\to 5\\pi/(96\\sqrt2)$ is exactly what "
          f"matching (B14) to the Chapman-Enskog viscosity gives ({tf(R['B']['inverse_is_ce'])}, §3); the "
          "`linear` grouping instead grows like $\\chi$ near packing, which turns the slip coefficient negative "
          "(tables below). (B14) carries $d\\,B$, so $B$ multiplies $d/\\sigma_0$. The prefactor "
          "$\\sigma_0/d$ follows from $\\eta = y/d$. `printed` reads the two solidi of (17) by one rule, "
          f"{Rd.SOLIDUS_RULE}; `printed_wall` reads them by two (the `linear` grouping: $(5/8)\\nu\\chi$ "
          "left to right, $/12\\sqrt2$ as $/(12\\sqrt2)$) and keeps the derived bulk. Both keep every term as "
          "printed except the misprints no reading can use, each impossible or inconsistent:")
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
    section_forms(doc, R)


def _ratio_P_eps(red_):
    """P/eps = tan^2(alpha) nu F0/(F1 F2) of a reduction, over tan^2(alpha): from (31), (32), (38), (52)."""
    return sp.simplify(nu * red_.F0 / (red_.F1 * red_.F2))


def section_forms(doc: Doc, R: Results):
    """§7, continued: the switches between a derived form and a computable printed one (FORM_SWITCHES)."""
    from ..printed import PRINTED as P
    from .checks import is_zero
    from .shared import F0s
    rd = red()
    sw = C.reduce_laws(switched=True)
    f0_mu, f3_nu, f3_rounded = C.BULK_SWITCHES
    derived = C.BULK_DERIVED

    def at(e, **on):
        vals = dict(derived)
        vals.update({getattr(C, k): v for k, v in on.items()})
        return sp.simplify(e.subs(vals))

    doc.h("Printed forms that contradict the derivation but can be computed", 3)
    doc.p("Four printed forms of the bulk and the wall contradict the laws they come from, yet can be run: each "
          "((37) twice, its bracket and its coefficient) is "
          "a switch of its own (`FORM_SWITCHES` of `symbolic/readings.py`; `ModelOptions` and a scene file's "
          "`[model]` table take it by name), a parameter of the one generated system (coefficients, collocation "
          "system and its Jacobian, wall conditions, the census's top-down system), derived from the law it "
          "changes. No reading sets them: `derived`, `printed` and `paper_fit` all take the derived value (the "
          "first below), so no reading's numbers depend on them. The production/dissipation ratio follows from "
          "(31), (32), (38) and $\\hat S/\\hat N = \\tan\\alpha$ (52): $P/\\epsilon = \\tan^2\\alpha\\,\\nu F_0/(F_1F_2) = "
          "\\tan^2\\alpha\\,F_0^2/(F_1\\alpha_0\\chi\\xi)$ with $\\xi = (1 + r)(1 - r + 2\\mu)$ by (36).")
    rows = [[f"`{name}`", ", ".join(f"`{v}`" for v in values), f"`{param}`",
             ", ".join(f"{v:g}" for v in values.values())] for name, (param, values) in Rd.FORM_SWITCHES.items()]
    doc.table(["switch", "values (default first)", "parameter", "its numbers"], rows, [0.2, 0.35, 0.15, 0.2])
    out = {}
    # the printed bulk: all three on reproduce (34), (36), (37) exactly
    F0p = at(sw.F0, f0_mu=1)
    ok34, _ = is_zero(F0p - P["(34)"].expr)
    F2p = at(sw.F2, f0_mu=1)
    ok36, _ = is_zero(F2p - P["(36)"].expr.subs(F0s, F0p))
    F3p = at(sw.F3, f0_mu=1, f3_nu=1, f3_rounded=1)
    ok37, _ = is_zero(F3p - P["(37)"].expr.subs(F0s, F0p))
    ratio_f0 = sp.factor(_ratio_P_eps(C.reduce_laws(True)).subs({**derived, f0_mu: 1}) / _ratio_P_eps(rd))
    ok_sq, _ = is_zero(ratio_f0 - (F0p / rd.F0) ** 2)
    chi6 = Cl.chi_of("ma_ahmadi")
    sample = {nu: sp.Rational(1, 2), r: sp.Rational(84, 100), mu: sp.Rational(3, 10)}
    chi_s = chi6.subs({nu: sample[nu], z: 1 - sample[nu] / C.NU_M})
    ratio_num = float(ratio_f0.subs(chi, chi_s).subs(sample))
    out["f0_collision"] = dict(ok34=ok34, ok36=ok36, ratio=ratio_f0, ratio_is_square=ok_sq, ratio_at=ratio_num)
    doc.h("`f0_collision`: $4\\nu\\chi$ (8) or $4\\mu\\chi$ (34)", 4)
    doc.p(f"Printed (34): ${P['(34)'].latex}$. Derived from (8): $F_0 = {L(rd.F0)}$. The switch puts $4\\mu\\chi$ "
          "into the collisional pressure of (8), so that $F_0 = P/(\\rho k)$ is the printed (34) "
          f"({tf(ok34)}) and $\\hat N = \\nu w^2F_0$ (30) with it; $\\epsilon$ and $\\hat K$ are those of (4), (11), so "
          f"$F_2$ and $F_3$ take the printed (36), (37) with the printed $F_0$ ((36): {tf(ok36)}). "
          f"$P/\\epsilon$ printed/derived $= {L(ratio_f0)}$ $= (F_0^{{(34)}}/F_0^{{(8)}})^2$: {tf(ok_sq)}; "
          f"{fnum(ratio_num, 4)} at $\\nu = 0.5$, $r = 0.84$, $\\mu = 0.3$ ($\\chi$ of (6)): with $\\mu < \\nu$ the "
          "printed pressure is smaller, so the dense bulk produces less than it dissipates. At the wall: the slip "
          "(49) through $\\nu F_0 G_2/F_1$, and $w_w$ through $\\hat N_0 = \\nu w^2 F_0$.")
    # f3_bracket and f3_coefficient
    F3b = at(sw.F3, f3_nu=1)
    F3c = at(sw.F3, f3_rounded=1)
    rb = sp.factor(sp.simplify(F3b / rd.F3))
    rc = sp.nsimplify(sp.simplify(F3c / rd.F3))
    ok_rc = sp.simplify(rc - sp.Rational(1422, 10000) / sp.Rational(853, 6000)) == 0
    out["f3_bracket"] = dict(ratio=rb, ok37=ok37)
    out["f3_coefficient"] = dict(ratio=rc, ok=ok_rc)
    doc.h("`f3_bracket` and `f3_coefficient`: the bracket and the coefficient of (37)", 4)
    doc.p(f"Printed (37): ${P['(37)'].latex}$. Derived from (9), (11), (12): $F_3 = {L(rd.F3)}$. `f3_bracket = "
          "'nu_chi'` puts $12.12\\nu\\chi$ for $12.12\\nu^2\\chi$ into the bracket of $\\kappa$ (12), "
          f"`f3_coefficient = 'printed'` the coefficient 0.1422 for $(5/3)(0.0853) = 853/6000$; with both (and "
          f"`f0_collision = 'mu'`) $F_3$ is the printed (37): {tf(ok37)}. $F_3$ printed/derived: bracket "
          f"${L(rb)}$, coefficient ${L(rc)}$ ({tf(ok_rc)}: $0.1422/(853/6000)$). Both change $\\kappa$, so the "
          "concentration-gradient flux of (11), which carries the same $\\kappa$, follows them when it is kept. "
          "$P/\\epsilon$ does not contain $F_3$: unchanged. At the wall: $q(0)$ is unchanged, its gradient "
          "$w'_w = -q(0)/F_3$ (33) scales with $1/F_3$.")
    # wall_energy_sign
    r50 = R["50"]["ratio"]
    out["wall_energy_sign"] = dict(ratio=r50)
    doc.h("`wall_energy_sign`: the sign of (47)/(50)", 4)
    doc.p(f"Printed (50): ${P['(50)'].latex}$. Derived from (14) with $\\lambda$ inward and (33): "
          "$q(0) = \\hat K_w/\\hat N_w = \\tan\\alpha\\,\\hat u_w - \\tfrac32 C_w w_w$, i.e. "
          "$w'_w = -q(0)/F_3$. Printed/derived $= " + L(r50) + "$ (§3). `wall_energy_sign = 'printed'` sets "
          "$q(0) = -(\\tan\\alpha\\,\\hat u_w - \\tfrac32 C_w w_w)$ (the parameter `q_sign` = -1): the wall then "
          "takes from the flow what the derived condition gives it. $P/\\epsilon$ is a bulk ratio: unchanged; at "
          "the wall the net supply $q_w/w$ of the energy budget changes sign.")
    # shear_rate
    r54 = R["54"]["ratio"]
    out["shear_rate"] = dict(ratio=r54)
    doc.h("`shear_rate`: (38) or (54)", 4)
    doc.p(f"Printed (54): ${P['(54)'].latex}$. Derived (38): ${P['(38)'].latex}$, from (30), (31). (54)/(38) "
          f"$= {L(r54)}$ $= 1/F_0$ (§2). `shear_rate = 'eq54'` integrates the velocity by (54): "
          "$\\hat u' = \\tan\\alpha\\,\\nu w/F_1$, in the collocation system (and its Jacobian), the census's "
          "velocity quadrature (with its free-surface start $u_1$) and the §5 scheme's step (v). The energy "
          "balance keeps the production of (38), as (39) and (57) print it, so $P/\\epsilon$ is unchanged; the "
          "slip (49) keeps $F_0$ too, as printed. What changes is the velocity above the wall, hence the flow rate "
          "and the surface velocity; the shear stress $\\hat S = F_1 w\\hat u'$ (31) no longer equals "
          "$\\tan\\alpha\\,\\hat N$ with this velocity, which is why the balances are checked with (38)'s rate.")
    R["forms"] = out
