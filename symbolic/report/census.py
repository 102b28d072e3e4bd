"""§6 of the report, continued: the census system, the model integrated from the free surface down
(:mod:`symbolic.topdown`), each relation checked against the collocation system of §6."""
from __future__ import annotations

import sympy as sp

from .. import system as Sy
from .. import topdown as TD
from .checks import L, is_zero
from .doc import Doc, Results


def section_census(doc: Doc, R: Results):
    T = TD.build_topdown()
    ts = TD.top_series()
    lim, chi0 = TD.dilute_limits()
    c = Sy.COEFFICIENT_SYMBOLS
    s, Qh = TD.s, TD.Qh
    V = Sy.build_factored()
    doc.h("The census system: the model from the free surface down", 3)
    doc.p("In the overburden $\\hat N$ (25) the streamwise balance gives $\\hat S = \\hat N\\tan\\alpha$ at every "
          "depth (52), and (27) gives $d\\eta = -d\\hat N/(\\nu\\cos\\alpha)$. The energy balance (29) with the flux "
          "law (11) is then a system in $\\hat N$ that does not contain the holdup $m$: the holdup enters only "
          "through the wall, which sits at $\\hat N_w = m\\cos\\alpha$. One family of trajectories from the free "
          "surface, labelled by its top temperature $w_\\mathrm{top}$, therefore carries the steady states of every "
          "holdup (`symbolic/topdown.py`, generated into `bvp_chute/_generated/topdown.py`; the census of "
          "`bvp_chute/solve/census.py` integrates it).")
    doc.p("Independent variable $s = \\ln\\hat N$ (increasing downward); states $\\phi$, "
          "$Q_h = \\hat K/(\\hat N^2 w)$, the depth $\\zeta$ below the start ($d\\zeta/ds = -d\\eta/ds$), "
          "$U_h = U/\\hat N$ with $U$ the velocity lost from the start ($dU/ds = -d\\hat u/ds$) and "
          "$V_h = V/\\hat N^2$, $V = \\int U\\,d\\hat N$ (the flow rate needs it); $w^2 = \\hat N/G(\\nu)$ by (30), "
          "$D = 2Gc_g k_{cg} + G'k_3$ ($c_g$ = 1 with the concentration-gradient flux, 0 without). Derived from "
          "the local rates of §6 by $d/ds = (d/d\\eta)/(d\\ln\\hat N/d\\eta)$ and $q = \\hat N Q_h w$ (shown, "
          "like everything in this section, with the switches to the printed forms of §7 at their derived values; "
          "the generated system carries them as parameters):")
    names = ("\\phi", "Q_h", "\\zeta", "U_h", "V_h")
    for n, e in zip(names, T.rhs):
        doc.eq(f"\\frac{{d{n}}}{{ds}} = " + L(_show(e)))
    # check: the census rates are the overburden system's in the other variable (x = ln N0 - s)
    N0, xx, q = Sy.N0, Sy.x, Sy.q
    N = sp.exp(s)
    w_s = sp.sqrt(N / c["G"])
    sub = {xx: sp.log(N0) - s, q: N * Qh * w_s}
    ob = [e.subs(sub) for e in V.rhs["overburden"]]          # d/dx of (eta, u, phi, q)
    ok_phi, how_phi = is_zero(T.rhs[0] + ob[2])
    ok_zeta, how_zeta = is_zero(T.rhs[2] - ob[0])
    ok_u, how_u = is_zero(N * (T.rhs[3] + TD.Uh) - ob[1])
    dlnw = (1 - c["dG_dnu"] / c["G"] * Sy.nu * Sy.z * T.rhs[0]) / 2
    ok_q, how_q = is_zero(N * w_s * (Qh + T.rhs[1] + Qh * dlnw) + ob[3])
    R["census_rates"] = all((ok_phi, ok_zeta, ok_u, ok_q))
    doc.p("Check against the overburden system of §6 with $x = \\ln\\hat N_0 - s$ (so $d/ds = -d/dx$), "
          f"$q = \\hat N Q_h w$: $\\phi$ {('agrees' if ok_phi else 'DIFFERS')} ({how_phi}), $\\zeta = -\\eta$ + const "
          f"{('agrees' if ok_zeta else 'DIFFERS')}, $U = -\\hat u$ + const {('agrees' if ok_u else 'DIFFERS')}, "
          f"$q$ {('agrees' if ok_q else 'DIFFERS')} ({how_q}). The rates of $\\phi$ and $Q_h$ contain no square "
          "root of $\\hat N/G$ ($w$ cancels) and no $\\hat N_0$: `build_topdown` refuses to build otherwise.")
    doc.p("The wall. (50) says $q(0) = \\tan\\alpha\\,\\hat u_w - \\tfrac32 C_w w_w$ with $\\hat u_w$ of (49), linear "
          "in $w$; divided by $w$ it is a function of the wall state alone, the wall residual")
    Rnu = sp.expand(T.residual - N * Qh)
    doc.eq("r(s, \\phi, Q_h) = \\hat N Q_h - R(\\nu),\\qquad R(\\nu) = " + L(_show(-Rnu)))
    doc.p("A steady state of holdup $m$ is a zero of $r$ at $s = \\ln(m\\cos\\alpha)$ on a trajectory of the family.")
    # the free surface
    F0_0, F1_0, F2n, k30, kc = (sp.Symbol(n, positive=True) for n in TD.LIMIT_NAMES)
    doc.p("The free-surface start. As $\\hat N \\to 0$, $\\nu \\to 0$ and the coefficients take their dilute "
          "limits (with $\\chi(0) = \\chi_0$; every closure has $\\chi_0 = 1$):")
    labels = {"F0_0": "F_0^0 = F_0(0)", "F1_0": "F_1^0 = F_1(0)", "F2_nu_0": "f_2 = \\lim F_2/\\nu",
              "k3_0": "k_3^0 = k_3(0)", "kcg_nu_0": "\\kappa_0 = \\lim \\nu k_{cg}"}
    for k_, v in lim.items():
        doc.eq(labels[k_] + " = " + L(sp.simplify(v.subs(Sy.FORM_DERIVED))))
    sym = {F0_0: sp.Symbol("F_0^0"), F1_0: sp.Symbol("F_1^0"), F2n: sp.Symbol("f_2"),
           k30: sp.Symbol("k_3^0"), kc: sp.Symbol("kappa_0"), Sy.cg_flux: sp.Symbol("c_g")}
    doc.p("Then $d\\ln w/ds \\to \\beta$, $Q_h \\to q_1$, $U \\sim u_1 w_\\mathrm{top}\\hat N^{1+\\beta}$, and without "
          "the concentration-gradient flux $w = w_\\mathrm{top}(1 + w_2\\hat N^2 + \\dots)$:")
    for n, e in (("\\beta", ts.beta), ("q_1", ts.q1), ("u_1", ts.u1), ("w_2", ts.w2)):
        doc.eq(n + " = " + L(_show(e.subs(sym))))
    doc.p("(`top_series` checks $\\beta$ and $q_1$ against the system's own rates in the limit $\\nu \\to 0$, "
          "then $\\hat N \\to 0$.) With the flux ($c_g = 1$), $\\beta > 0$: energy is carried up the concentration "
          "gradient and $w \\to 0$ like $\\hat N^\\beta$ at the surface; the label is then "
          "$w_\\mathrm{top} = \\lim w\\hat N^{-\\beta}$. A trajectory starts where $\\nu = 10^{-12}$ to leading order "
          "(below $\\hat N_w e^{-26}$ for a state to be polished by collocation over $x \\in [0, 25]$), with "
          "$\\nu$ from $\\hat N = G(\\nu) w^2$ (bracketed Newton: $G = \\nu F_0$ increases with $\\nu$ for every "
          "closure, tested), $Q_h = q_1$, $U_h = u_1 w_\\mathrm{top}\\hat N^\\beta$, $V_h = U_h/(2+\\beta)$, "
          "$\\zeta = 0$. What this leaves out costs nothing that matters: the $O(\\hat N^2)$ and $O(\\nu)$ "
          "corrections to $w$ only relabel the trajectory (a state found on it is exact; its $w_\\mathrm{top}$ is "
          "off by $|w_2|\\varepsilon^2 \\approx 10^{-25}$), and the other solution of the $Q_h$ equation behaves "
          "like $\\hat N^{-(2+\\beta)}$ (a flux that does not vanish at the surface, excluded by (41)), so an error "
          "in the starting $Q_h$ decays like $(\\varepsilon/\\hat N)^{2+\\beta}$ going down. A start four decades "
          "nearer the surface changes $\\phi$ and $Q_h$ at $\\hat N = 10^{-3}$ by less than $10^{-12}$ "
          "(`tests/test_census.py`).")
    # the two limits
    e_ = sp.Symbol("epsilon", positive=True)
    Nn = sp.Symbol("\\hat N", positive=True)
    dil = {c["G"]: F0_0 * e_, c["dG_dnu"]: F0_0, c["F1"]: F1_0, c["F2"]: F2n * e_, c["k3"]: k30,
           c["k_cg"]: kc / e_, c["F3"]: k30 / (F0_0 * e_), Sy.nu: e_, Sy.z: 1}
    qlim = sp.limit(sp.simplify(T.rhs[1].subs(dil).subs(sp.exp(s), Nn)), e_, 0)
    doc.p("The ends of the family. As $w_\\mathrm{top} \\to \\infty$, $\\nu = O(w_\\mathrm{top}^{-2})$ at every depth "
          "of interest and the $Q_h$ equation tends to its dilute limit, a function of $s$ alone:")
    doc.eq("\\frac{dQ_h}{ds} \\to " + L(_show(sp.simplify(qlim.subs(sym)))))
    doc.p("so $r \\to r_\\infty(s) = \\hat N Q_{h,\\infty}(s) - R(0)$: beyond the grid's hot end a zero is possible "
          "only where $r_\\infty$ is within $|r - r_\\infty|$ of zero. As $w_\\mathrm{top} \\to 0$ the column is packed "
          "to a vanishing gap $z$ and the rates tend to their packed limits ($\\chi \\sim z^{-0.678}$ for (6): "
          "$G/F_1$, $F_2$, $F_3$ and $\\phi'$ stay finite), $r \\to r_0(s)$. The census computes both limit "
          "residuals on trajectories with $w_\\mathrm{top} = 10^{\\pm 60}$, on which the coefficients are evaluated "
          "at $z$ or $\\nu/\\nu_m$ clipped to $10^{-100}$ (the corrections there are $O(z^{0.678}) = 10^{-68}$ and "
          "$O(\\nu)$), started 40 units of $s$ above the shallowest holdup asked for. An end of the grid is "
          "certified when $r$ there has the sign of the limit and is within half the limit's distance from zero "
          "of it, or grows toward the end over the whole last decade with the limit beyond it (an infinite "
          "limit: the linear grouping of $B$ makes $R \\to -\\infty$ at packing). Otherwise the grid is extended "
          "by two decades, up to $w_\\mathrm{top} \\in [10^{-8}, 10^{10}]$. Where a limit residual vanishes, a "
          "branch of states runs to that end at that holdup: an asymptote, reported as such.")
    doc.p("A trajectory that packs beyond a gap of $e^{-15}$ with $|\\hat K|/(\\hat N w) > 100$ is blowing up (the "
          "flux diverges at a finite depth); it ends there and the sign of its residual is kept below. Nothing in "
          "the census depends on a clock.")
    R["census"] = True


def _show(e):
    """``e`` with the generated code's names shown as the text writes them."""
    c = Sy.COEFFICIENT_SYMBOLS
    names = {TD.Qh: "Q_h", TD.Uh: "U_h", TD.Vh: "V_h", Sy.cg_flux: "c_g", c["dG_dnu"]: "G'", c["k_cg"]: "k_{cg}"}
    e = sp.sympify(e).subs(Sy.FORM_DERIVED)       # every form switch derived (§7 shows the printed forms)
    e = e.subs(sp.exp(TD.s), sp.Symbol("\\hat N", positive=True))
    return e.subs({k: sp.Symbol(v) for k, v in names.items()})


__all__ = ["section_census"]
