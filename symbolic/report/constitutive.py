"""§1 and §2 of the report: the constitutive laws (4)-(12) reduced to (24)-(39), the sign
convention (25), the functions F0..F3 of (34)-(37) and their limits at nu -> 0 and nu -> nu_m.

Errata rows added here: 2, 3, 4, 16b, 16c, N1.
"""
from __future__ import annotations

import sympy as sp

from .. import closures as Cl
from .. import constitutive as C
from .. import printed as Pm
from ..printed import PRINTED as P
from .checks import L, XI, compare, fnum, frep, is_const, is_zero, limit_nu0, primes, tf, xi_form
from .doc import Check, Doc, Results
from .shared import DNU, DU, DW, F0s, F1s, chi, mu, nu, r, red, w, z


def section_constitutive(doc: Doc, R: Results):
    rd = red()
    doc.h("1. Constitutive laws (4)-(12) reduced to (24)-(39)")
    doc.p("`constitutive.reduce_laws()` substitutes the fully developed fields (24) and the scalings (26) into "
          "the laws (4)-(12) as stated, with $\\chi$ kept as an opaque symbol. Here $w$, $w'$, $u'$, $\\nu'$ "
          "denote $w$, $dw/d\\eta$, $d\\hat u/d\\eta$, $d\\nu/d\\eta$ at a point. The derived non-dimensional "
          "fields are:")
    for name, sym in (("N_hat", r"\hat N = -\hat\tau_{yy}"), ("S_hat", r"\hat S = \hat\tau_{xy}"),
                      ("eps_hat", r"\hat\epsilon"), ("K_hat", r"\hat K"), ("K_cg", r"\hat K_{cg}")):
        e = primes(getattr(rd, name))
        doc.eq(sym + " = " + L(e))
    doc.p("($\\hat K_{cg}$ is the concentration-gradient part of (11); §4 drops it.)")

    # (7) dimensions -----------------------------------------------------------
    dimsys, d_printed, d_stress, d_beta = P["(7)"].expr()
    dep = dimsys.get_dimensional_dependencies(d_printed / d_stress)
    dep_beta = dimsys.get_dimensional_dependencies(d_beta / d_stress)
    dep_txt = " ".join(f"{k.name}^{{{v}}}" for k, v in dep.items()) or "1"
    yy = sp.Symbol("y")
    ufield = sp.Matrix([sp.Function("u")(yy), 0, 0])
    div_u = sum(sp.diff(ufield[i], s) for i, s in enumerate((sp.Symbol("x"), yy, sp.Symbol("z"))))
    ok7 = not dep
    R["7"] = dict(dep=dep_txt, div=div_u)
    doc.check(Check("(7)", "bulk term, dimensions",
                    r"\dim\left[\beta k^{1/2}\,\partial u/\partial x\right]/\dim[P] = "
                    + ("1" if not dep_beta else str(dep_beta)),
                    r"\dim\left[\tfrac{2}{3}\rho k^{1/2}\,\partial u_k/\partial x_k\right]/\dim[P] = \mathrm{"
                    + dep_txt + "}",
                    f"the printed bulk term is not a stress (ratio of dimensions: $\\mathrm{{{dep_txt}}}$); a viscosity "
                    f"($\\beta$-like, $\\rho_0 d$) is missing. No effect on the model: for (24) "
                    f"$\\partial u_k/\\partial x_k = {L(div_u)}$ (computed).", ok7))
    R.erratum(
        "N1", "(7)", "bulk term $\\frac23\\rho k^{1/2}\\partial u_k/\\partial x_k$", "a viscosity ($\\propto\\rho_0 d$) "
        "is needed for a stress", f"dimension of printed term / stress: $\\mathrm{{{R['7']['dep']}}}$; for (24) "
        f"$\\partial u_k/\\partial x_k = {L(R['7']['div'])}$.", "No effect on the steady model; the unsteady "
        "balances (stability, the model's transient) read it as $\\tfrac23\\beta k^{1/2}$, a traceless deviator "
        "(§6, the unsteady balances).")

    # (25) sign convention ------------------------------------------------------
    Ssym, Nsym, Keta, eps = Pm.S, Pm.N, Pm.K_eta, Pm.eps_hat
    tau_yy = -rd.N_hat          # Reduction: N_hat = -tau_yy (tensile-positive (7))
    tau_xy = rd.S_hat
    dN_der, dS_der = C.momentum_equations()      # d(-tau_yy)/deta, d(tau_xy)/deta from (2)
    dtau_yy, dtau_xy = -dN_der, dS_der
    printed25 = P["(25)"].expr
    conv = {"printed": (printed25["N"].subs(Pm.tau_yy, tau_yy), printed25["S"].subs(Pm.tau_xy, tau_xy),
                        printed25["N"].subs(Pm.tau_yy, dtau_yy), printed25["S"].subs(Pm.tau_xy, dtau_xy)),
            "derived": (-tau_yy, tau_xy, -dtau_yy, dtau_xy)}
    rows = []
    res25 = {}
    for cname, (Nc, Sc, dNc, dSc) in conv.items():
        res = {}
        res["(27)"] = sp.simplify(P["(27)"].expr / dNc)
        res["(28)"] = sp.simplify(P["(28)"].expr / dSc)
        # (29) against (3): dK/deta - tau_xy du/deta + eps = 0 (production of (3) is tau_ji du_i/dx_j)
        r29 = P["(29)"].expr.subs({Ssym: Sc, Keta: Keta, eps: rd.eps_hat})
        r3 = Keta - rd.production + rd.eps_hat
        res["(29)"] = sp.simplify(r29 - r3)
        res["(30)"] = sp.simplify(P["(30)"].expr.subs(F0s, rd.F0) / Nc)
        res["(31)"] = sp.simplify(P["(31)"].expr.subs(F1s, rd.F1) / Sc)
        res25[cname] = res
    R["25"] = res25
    for eqn in ("(27)", "(28)", "(30)", "(31)"):
        rows.append([eqn, f"$({L(res25['printed'][eqn])})$", f"$({L(res25['derived'][eqn])})$"])
    rows.append(["(29)", f"residual difference ${L(primes(res25['printed']['(29)']))}$",
                 f"residual difference ${L(primes(res25['derived']['(29)']))}$"])
    doc.h("(25) sign convention", 3)
    doc.p("(7) is tensile-positive ($\\tau_{yy} = -P + \\dots$). The momentum balance (2) with "
          "$b = g(\\sin\\alpha, -\\cos\\alpha, 0)$ gives (computed) "
          f"$d\\hat\\tau_{{yy}}/d\\eta = {L(dtau_yy)}$, $d\\hat\\tau_{{xy}}/d\\eta = {L(dtau_xy)}$. "
          "The table gives printed/implied for (27), (28), (30), (31) (1 = agrees) and, for (29), printed "
          "residual minus the residual of (3) (0 = agrees), under the printed (25) $N = \\tau_{yy}$, "
          "$S = -\\tau_{xy}$ and under $N = -\\tau_{yy} = P$, $S = \\tau_{xy}$:")
    doc.table(["equation", "with (25) as printed", "with $N = -\\tau_{yy}$, $S = +\\tau_{xy}$"], rows, [0.12, 0.4, 0.4])
    ok_der = all(res25["derived"][e] == 1 for e in ("(27)", "(28)", "(30)", "(31)")) and res25["derived"]["(29)"] == 0
    ok_pr = all(res25["printed"][e] == 1 for e in ("(27)", "(28)", "(30)", "(31)")) and res25["printed"]["(29)"] == 0
    R["25"]["ok_derived"], R["25"]["ok_printed"] = ok_der, ok_pr

    # (34)-(37) ----------------------------------------------------------------
    doc.h("(34)-(37) the functions F0..F3", 3)
    F0p = P["(34)"].expr
    ok, v = compare(rd.F0, F0p)
    d34 = sp.factor(F0p - rd.F0)
    R["34"] = dict(diff=d34, ok=ok, zero_at=sp.solve(d34, mu))
    doc.check(Check("(34)", "F0", "F_0 = " + L(rd.F0), "F_0 = " + L(F0p),
                    v + f"; zero only for $\\mu = {L(R['34']['zero_at'][0])}$ ((8) has $4\\nu\\chi$).", ok))
    R.erratum(
        "2", "(34)", "$F_0 = \\frac13[2(1 + 4\\mu\\chi) + \\dots]$", "$F_0 = \\frac13[2(1 + 4\\nu\\chi) + \\dots]$ (8)",
        f"printed $-$ derived $= {L(R['34']['diff'])}$ (zero only for $\\mu = \\nu$).",
        "$F_0$ derived from (8): $4\\nu\\chi$ (default); the printed form is a switch, "
        "`ModelOptions.f0_collision = 'mu'` (§7).")
    ok, v = compare(rd.F1, P["(35)"].expr)
    R["35"] = ok
    doc.check(Check("(35)", "F1", "F_1 = " + L(rd.F1), "F_1 = " + L(P["(35)"].expr), v, ok))
    F2p = P["(36)"].expr.subs(F0s, rd.F0)
    ok, v = compare(rd.F2, F2p)
    R["36"] = ok
    doc.check(Check("(36)", "F2 (with the derived F0 for F0)", "F_2 = " + L(rd.F2), "F_2 = " + L(P["(36)"].expr),
                    v, ok))
    # (37): coefficient and bracket
    br_der = 1 / chi + sp.Rational(48, 10) * nu + sp.Rational(1212, 100) * nu**2 * chi
    coef_der = sp.simplify(rd.F3 * nu * rd.F0 / ((1 + r**2) * br_der))
    F3p = P["(37)"].expr.subs(F0s, rd.F0)
    coef_pr = sp.Rational(1422, 10000)
    br_pr = sp.simplify(F3p * nu * rd.F0 / ((1 + r**2) * coef_pr))
    rel = (coef_pr - coef_der) / coef_der
    ok, v = compare(rd.F3, F3p)
    R["37"] = dict(coef_der=coef_der, rel=rel, br_diff=sp.factor(br_pr - br_der), ok=ok,
                   coef_is_const=is_const(coef_der, {nu, chi, r, mu}))
    doc.check(Check("(37)", "F3", "F_3 = " + L(rd.F3), "F_3 = " + L(P["(37)"].expr),
                    v + f". Split: derived $F_3 \\nu F_0/[(1+r^2)(\\chi^{{-1}} + 4.8\\nu + 12.12\\nu^2\\chi)] = "
                    f"{frep(coef_der)} = {L(coef_der, decimals=False)}$ (a constant; equal to $(5/6)(0.0853)(2)$, "
                    "from (12) and "
                    f"$dk/d\\eta = 2 d g\\, w\\, w'$: {sp.Rational(5, 3) * C.BETA0_COEF == coef_der}), "
                    f"printed 0.1422, relative difference ${fnum(rel, 3)}$; printed bracket $-$ derived bracket "
                    f"$= {L(R['37']['br_diff'])}$ (printed $12.12\\nu\\chi$, (12) has $12.12\\nu^2\\chi$).", ok))
    r37 = R["37"]
    R.erratum(
        "3", "(37)", "$0.1422(1+r^2)(\\chi^{-1} + 4.8\\nu + 12.12\\nu\\chi)/(\\nu F_0)$",
        f"${frep(r37['coef_der'])}\\,(1+r^2)(\\chi^{{-1}} + 4.8\\nu + 12.12\\nu^2\\chi)/(\\nu F_0)$",
        f"bracket: printed $-$ derived $= {L(r37['br_diff'])}$; coefficient derived $= {frep(r37['coef_der'])}$ "
        f"(constant: {tf(r37['coef_is_const'])}), printed 0.1422, relative difference ${fnum(r37['rel'], 3)}$: "
        f"0.1422 is ${frep(r37['coef_der'])}$ rounded to four digits, not a misprint; the misprint is $\\nu\\chi$ "
        "for $\\nu^2\\chi$.",
        f"Exact ${frep(r37['coef_der'])} = {L(r37['coef_der'], decimals=False)} = (5/3)(0.0853)$ (every reading) "
        "and $\\nu^2\\chi$ from (12) by default; each printed form is a switch, `ModelOptions.f3_bracket = "
        "'nu_chi'` and `f3_coefficient = 'printed'` (§7).")

    # (32), (33) and the neglected term -------------------------------------------
    chk32 = sp.simplify(rd.eps_hat - rd.N_hat * w * rd.F2)
    lat32 = P["(32)"].latex
    R["32"] = dict(ok=chk32 == 0, symbol_e=r"\hat{e}" in lat32)
    doc.check(Check("(32)", "dissipation", r"\hat\epsilon - \hat N w F_2 = " + L(chk32), lat32,
                    f"the relation holds with the derived $F_2$ (residual {L(chk32)}); the printed left-hand side "
                    f"is the symbol $\\hat e$ (found in the printed LaTeX: {R['32']['symbol_e']}), (26) defines "
                    f"$\\hat\\epsilon$.", chk32 == 0))
    R.erratum(
        "16c", "(32)", "$\\hat e = \\hat N w F_2$", "$\\hat\\epsilon = \\hat N w F_2$",
        f"relation holds: {tf(R['32']['ok'])}; symbol $\\hat e$ in the printed LaTeX: {tf(R['32']['symbol_e'])}.",
        "Typographical.")
    chk33 = sp.simplify(rd.K_hat - rd.K_cg + rd.F3 * rd.N_hat * DW)
    mom_has_dnu = any(e.has(DNU) for e in C.momentum_equations())
    R["33"] = dict(ok=chk33 == 0, K_cg=rd.K_cg, K_has_dnu=rd.K_hat.has(DNU), mom_has_dnu=mom_has_dnu)
    doc.check(Check("(33)", "energy flux", r"\hat K - \hat K_{cg} + F_3 \hat N w' = " + L(chk33)
                    + r",\qquad \hat K_{cg} = " + L(primes(rd.K_cg)), P["(33)"].latex,
                    f"(33) holds once the concentration-gradient term $\\hat K_{{cg}} \\neq 0$ of (11) is dropped. "
                    f"§4 says the term is neglected \"in equation (2)\": the reduced momentum equations (2) contain "
                    f"$\\nu'$: {mom_has_dnu}; the flux (11) contains $\\nu'$: {R['33']['K_has_dnu']} (computed), "
                    f"so (11) is meant.", chk33 == 0))
    R.erratum(
        "16b", "§4 text", "'in equation (2), the diffusion of energy due to the concentration gradient is neglected'",
        "the term is in (11)", f"reduced (2) contains $\\nu'$: {tf(R['33']['mom_has_dnu'])}; (11) contains "
        f"$\\nu'$: {tf(R['33']['K_has_dnu'])}.", "`ModelOptions.concentration_gradient_flux` (default false, as §4).")

    # (38), (54) -----------------------------------------------------------------
    du_der = sp.solve(sp.Eq(rd.S_hat, Ssym), DU)[0]
    sub_fields = {F0s: rd.F0, F1s: rd.F1, Nsym: rd.N_hat}
    p38 = P["(38)"].expr.subs(sub_fields)
    ok38, v38 = compare(du_der, p38)
    p54 = P["(54)"].expr.subs(sub_fields)
    ratio54 = sp.simplify(p54 / du_der)
    R["38"] = ok38
    R["54"] = dict(ratio=ratio54, ratio_is_1_over_F0=sp.simplify(ratio54 * rd.F0) == 1)
    doc.check(Check("(38)", "velocity gradient", r"\frac{d\hat u}{d\eta} = " + L(du_der), P["(38)"].latex, v38, ok38))
    doc.check(Check("(54)", "velocity gradient in the iteration", r"\frac{d\hat u}{d\eta} = " + L(du_der),
                    P["(54)"].latex,
                    f"printed/derived $= {L(ratio54)}$, which is $1/F_0$: {R['54']['ratio_is_1_over_F0']} "
                    f"(computed); (54) drops the factor $F_0$ that (38) has.", False))
    R.erratum(
        "4", "(38), (54)", "(54): $d\\hat u/d\\eta = (\\nu/F_1)(\\hat S/\\hat N)\\,w$",
        "(38): $d\\hat u/d\\eta = (\\nu w F_0/F_1)(\\hat S/\\hat N)$",
        f"(38) equals the derived: {tf(R['38'])}; (54)/(38) $= {L(R['54']['ratio'])}$ $= 1/F_0$: "
        f"{tf(R['54']['ratio_is_1_over_F0'])}.", "The system uses (31): $\\hat u' = \\tan\\alpha\\,G w/F_1$ (= (38)) by default; (54) is a switch, "
        "`ModelOptions.shear_rate = 'eq54'` (§7).")

    # (39) -----------------------------------------------------------------------
    x = sp.Symbol("eta")
    nuf, chif, wf, uf = (sp.Function(n)(x) for n in ("nu", "chi", "w", "u"))
    sub = {nu: nuf, chi: chif, w: wf, DW: wf.diff(x), DU: uf.diff(x), DNU: nuf.diff(x)}
    Kf = (rd.K_hat - rd.K_cg).xreplace(sub)
    res3 = Kf.diff(x) - rd.production.xreplace(sub) + rd.eps_hat.xreplace(sub)   # (29) from (3), no cg
    res39 = P["(39)"].expr(rd.N_hat.xreplace(sub), rd.F0.xreplace(sub), rd.F1.xreplace(sub),
                           rd.F2.xreplace(sub), rd.F3.xreplace(sub), nuf, rd.S_hat.xreplace(sub), wf, x)
    s39 = sp.simplify(res39 + res3)
    R["39"] = s39 == 0
    doc.check(Check("(39)", "energy equation",
                    r"\frac{d\hat K}{d\eta} - \hat\tau_{xy}\frac{d\hat u}{d\eta} + \hat\epsilon = 0,\quad "
                    r"\hat K = \hat K_{(11)} - \hat K_{cg}",
                    P["(39)"].latex,
                    f"with every field a function of $\\eta$ and the derived $\\hat N$, $\\hat S$, $F_i$: "
                    f"simplify(printed residual + derived residual) $= {L(s39)}$, i.e. (39) is the derived "
                    f"energy balance multiplied by $-1$.", s39 == 0))


def limit_num(F, rd_name):
    """Leading term of F as nu -> nu_m: F ~ A z^(-e), z = 1 - nu/nu_m.  Returns (e, A) (A numeric in r, mu)."""
    ce = Cl.chi_of(rd_name)
    cz = ce.subs(nu, C.NU_M * (1 - z))
    a = -sp.limit(z * sp.diff(sp.log(cz), z), z, 0, "+")
    if a == 0:                                   # chi finite at nu_m
        val = xi_form(sp.simplify(F.subs(chi, ce.subs(z, 0)).subs(nu, C.NU_M)))
        num, den = sp.fraction(sp.cancel(val))
        c0 = sp.expand(den).subs({XI: 0, r: 0})
        if c0 != 0 and den.free_symbols:
            val = sp.N(sp.expand(num / c0), 4) / sp.N(sp.expand(den / c0), 4)
        return sp.Integer(0), sp.N(val, 4), 0
    c = sp.limit(cz * z**a, z, 0, "+")           # chi ~ c z^-a
    X = sp.Symbol("X", positive=True)
    Fx = sp.together(F.subs(chi, X).subs(nu, C.NU_M))
    num, den = sp.fraction(Fx)
    m = sp.degree(sp.expand(num), X) - sp.degree(sp.expand(den), X)
    A = sp.limit(Fx / X**m, X, sp.oo)
    return a * m, sp.N(xi_form(A * c**m), 4), m


def section_limits(doc: Doc, R: Results):
    rd = red()
    doc.h("2. The derived F0..F3, k3 = nu F0 F3 and their limits")
    doc.p("Derived by `reduce_laws()` (chi opaque):")
    for name in ("F0", "F1", "F2", "F3", "k3"):
        doc.eq(f"{name[0]}_{name[1]} = " + L(getattr(rd, name)) if name != "k3"
               else r"k_3 = \nu F_0 F_3 = " + L(rd.k3))
    ok, how = is_zero(rd.k3 - nu * rd.F0 * rd.F3)
    doc.p(f"Check $k_3 = \\nu F_0 F_3$: {ok} ({how}).")
    # chi(0) = 1 for every distribution
    chi0 = {n: sp.limit(Cl.z_of_nu(Cl.chi_of(n)), nu, 0) for n in Cl.RADIAL_DISTRIBUTIONS}
    doc.p("Radial distributions (`closures.RADIAL_DISTRIBUTIONS`, $z = 1 - \\nu/\\nu_m$, $\\nu_m = 0.644$): "
          + "; ".join(f"`{n}`: $\\chi = {L(Cl.chi_of(n))}$, $\\chi(0) = {L(chi0[n])}$"
                      for n in Cl.RADIAL_DISTRIBUTIONS) + ".")
    R["chi0"] = chi0
    lim0 = {n: (lambda pc: (pc[0], xi_form(pc[1])))(limit_nu0(getattr(rd, n)))
            for n in ("F0", "F1", "F2", "F3", "k3")}
    R["lim0"] = lim0
    doc.p("Below $\\xi = (1 + r)(1 - r + 2\\mu)$. As $\\nu \\to 0$: every distribution has $\\chi = 1 + O(\\nu)$ (computed above), so the leading "
          "terms are the same for all three (computed with $\\chi = 1$, leading power of $\\nu$):")
    doc.table(["function", "nu -> 0", "behaviour"],
              [[f"${n[0]}_{n[1]}$" if n != "k3" else "$k_3$", f"${L(c)}\\,\\nu^{{{p}}}$",
                {0: "finite", 1: "vanishes like nu"}.get(p, "blows up like 1/nu" if p == -1 else f"power {p}")]
               for n, (p, c) in lim0.items()], [0.12, 0.6, 0.2])
    doc.p("As $\\nu \\to \\nu_m$ ($z \\to 0$), leading term $A\\,z^{-e}$ (for `carnahan_starling`, "
          "$\\chi(\\nu_m)$ is finite and the value at $\\nu_m$ is given):")
    rows = []
    limm = {}
    for n in ("F0", "F1", "F2", "F3", "k3"):
        row = [f"${n[0]}_{n[1]}$" if n != "k3" else "$k_3$"]
        for rdn in Cl.RADIAL_DISTRIBUTIONS:
            e, A, m = limit_num(getattr(rd, n), rdn)
            limm[(n, rdn)] = (e, A, m)
            if e == 0:
                row.append(f"${L(A)}$ (finite)")
            else:
                row.append(f"${L(A * z**(-sp.N(e, 4)))}$ (blows up, $\\propto \\chi^{{{m}}}$)")
        rows.append(row)
    R["limm"] = limm
    doc.table(["function"] + [f"`{n}`" for n in Cl.RADIAL_DISTRIBUTIONS], rows, [0.1, 0.29, 0.29, 0.29])
    blow = [n for n in ("F0", "F1", "F2", "F3", "k3") if limm[(n, "ma_ahmadi")][0] != 0]
    fin = [n for n in ("F0", "F1", "F2", "F3", "k3") if limm[(n, "ma_ahmadi")][0] == 0]
    R["blow"], R["finite_at_num"] = blow, fin
    mname = lambda n: f"${n[0]}_{n[1]}$" if n != "k3" else "$k_3$"
    doc.p(f"So near packing (singular $\\chi$) {', '.join(map(mname, blow))} blow up and "
          f"{', '.join(map(mname, fin))} tend to finite "
          f"limits (computed); with `carnahan_starling` all stay finite at $\\nu_m$. As $\\nu \\to 0$, "
          f"$F_3 \\propto \\nu^{{{lim0['F3'][0]}}}$ while $k_3 = \\nu F_0 F_3 \\to {L(lim0['k3'][1])}$, "
          f"which is why the flux is best carried as $\\hat K = -k_3 w^2 w'$ ($\\hat N F_3 = k_3 w^2$).")
