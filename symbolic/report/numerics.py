"""§5 of the report: the paper's computational model (51)-(65), and the truncation error of its
second difference on the non-uniform grid (53).

Errata rows added here: 12-15, 16a, N2.
"""
from __future__ import annotations

import re
from functools import lru_cache

import numpy as np
import sympy as sp

from .. import constitutive as C
from .. import printed as Pm
from .. import system as Sy
from .. import wall as Wl
from ..printed import PRINTED as P
from .checks import L, fnum, ftxt, is_zero, limit_nu0, tf, xi_form
from .doc import Check, Doc, Results
from .shared import F3s, WALL_CASES, alpha, chi, mu, nu, r, red, w, wall


@lru_cache(maxsize=None)
def taylor_second_difference():
    """Truncation error of a w_{j-1} - (a + c) w_j + c w_{j+1} for d/deta(A dw/deta) on eta_j = f(j Delta).

    Returns {"derived": (O(1) error, O(Delta) error), "printed": (...)} and the conservative
    coefficients (a, c) derived from the flux form.
    """
    D = sp.Symbol("Delta", positive=True)
    f1 = sp.Symbol("f_1", positive=True)
    f2, f3 = sp.symbols("f_2 f_3", real=True)
    w0, w1_, w2_, w3_ = sp.symbols("w_0 w_1 w_2 w_3", real=True)     # w and its eta-derivatives at eta_j
    A0, A1, A2 = sp.symbols("A_0 A_1 A_2", real=True)

    def eta(m):                    # f(s + m Delta) - f(s), Taylor
        tt = m * D
        return f1 * tt + f2 * tt**2 / 2 + f3 * tt**3 / 6

    def H(m):                      # h_{j+m} / Delta
        return sp.expand((eta(m + 1) - eta(m)) / D)

    Wf = lambda e: w0 + w1_ * e + w2_ * e**2 / 2 + w3_ * e**3 / 6
    Af = lambda e: A0 + A1 * e + A2 * e**2 / 2
    Hm, H0, Hp = H(-1), H(0), H(1)
    Am, Aj, Ap = Af(eta(-1)), Af(eta(0)), Af(eta(1))
    wm, wj, wp = Wf(eta(-1)), Wf(eta(0)), Wf(eta(1))
    # derived conservative coefficients: [A_{j+1/2}(w_{j+1}-w_j)/h_j - A_{j-1/2}(w_j-w_{j-1})/h_{j-1}] / ((h_{j-1}+h_j)/2)
    hm_, hj_, hp_ = Pm.h_jm, Pm.h_j, Pm.h_jp
    Wm, Wj, Wp = sp.symbols("W_m W_j W_p")
    flux = ((Pm.A_j + Pm.A_jp) / 2 * (Wp - Wj) / hj_ - (Pm.A_jm + Pm.A_j) / 2 * (Wj - Wm) / hm_) / ((hm_ + hj_) / 2)
    flux = sp.expand(flux)
    a_der = sp.factor(flux.coeff(Wm))
    c_der = sp.factor(flux.coeff(Wp))
    b_der = sp.factor(-flux.coeff(Wj))
    exact = A0 * w2_ + A1 * w1_
    out = {"a_der": a_der, "b_der": b_der, "c_der": c_der}
    for name, (a_e, c_e) in {"derived": (a_der, c_der), "printed": (P["(56)"].expr, P["(58)"].expr)}.items():
        # h = Delta H: the coefficients scale as 1/Delta^2, so with h -> H the sum is Delta^2 x operator
        sub = {hm_: Hm, hj_: H0, hp_: Hp, Pm.A_jm: Am, Pm.A_j: Aj, Pm.A_jp: Ap}
        Rr = (a_e * (wm - wj) + c_e * (wp - wj)).subs(sub)
        coefs = []
        d_ = Rr
        for kk in range(4):
            coefs.append(sp.cancel(d_.subs(D, 0) / sp.factorial(kk)))
            d_ = sp.diff(d_, D)
        if coefs[0] != 0 or coefs[1] != 0:
            raise RuntimeError("second difference has O(1/Delta^2) or O(1/Delta) terms")
        out[name] = (sp.factor(sp.cancel(coefs[2] - exact)), sp.factor(coefs[3]))
    return out


def _grid_demo():
    """Max error of both discrete operators on the grid (53) for a smooth test problem."""
    H = 20.0
    res = []
    for n in (38, 75, 150, 300):
        j = np.arange(1, n + 1)
        e = 0.5 * H * (1 - np.cos((j - 1) * np.pi / (n - 1)))        # (53)
        A = 1 + e / H
        wv = np.cos(e / 4)
        exact = (1 + e / H) * (-np.cos(e / 4) / 16) + (1 / H) * (-np.sin(e / 4) / 4)
        h = np.diff(e)
        row = [n]
        for kind in ("derived", "printed"):
            err = []
            for jj in range(1, n - 1):
                hm, hj = h[jj - 1], h[jj]
                hp = h[jj + 1] if jj + 1 < n - 1 else h[jj]
                a = (A[jj - 1] + A[jj]) / (hm * (hm + hj))
                c = (A[jj] + A[jj + 1]) / (hj * (hm + hj)) if kind == "derived" else \
                    (A[jj] + A[jj + 1]) / (hj * (hj + hp))
                Lw = a * wv[jj - 1] - (a + c) * wv[jj] + c * wv[jj + 1]
                err.append(abs(Lw - exact[jj]))
            err = np.array(err)
            mid = slice(len(err) // 4, 3 * len(err) // 4)
            row += [float(err.max()), float(err[mid].max())]
        res.append(row)
    return res


def section_numerics(doc: Doc, R: Results):
    rd = red()
    Wd = wall()
    doc.h("5. The computational model (§5)")
    # (51)
    x, H = sp.symbols("eta H", real=True)
    nuf = sp.Function("nu")
    Np = P["(51)"].expr(nuf, x, H)
    dNp = sp.diff(Np, x).doit()
    dN_der = C.momentum_equations()[0].subs(nu, nuf(x))
    s_ = sp.Dummy("s")
    N_der = sp.Integral(nuf(s_) * sp.cos(alpha), (s_, x, H))
    ok_int = sp.simplify(sp.diff(N_der, x).doit() - dN_der) == 0 and N_der.subs(x, H).doit() == 0
    nu0 = sp.Symbol("nu_0", positive=True)
    Np_const = sp.simplify(P["(51)"].expr(lambda q: nu0, x, H).doit())
    R["51"] = dict(ratio=sp.simplify(dNp / dN_der), ok_int=ok_int, const=Np_const)
    doc.check(Check("(51)", "integrated normal stress",
                    r"\hat N(\eta) = " + L(N_der) + r"\quad(\text{satisfies (27) and } \hat N(\hat H) = 0\text{: "
                    + str(ok_int) + "})", P["(51)"].latex,
                    f"d/d$\\eta$ of the printed right-hand side $= {L(dNp)}$; (27) requires ${L(dN_der)}$ "
                    f"(ratio ${L(R['51']['ratio'])}$). For constant $\\nu = \\nu_0$ the printed $\\hat N = "
                    f"{L(Np_const)} < 0$ for $\\eta < \\hat H$.", False))
    # (62)
    hs = sp.symbols("h_1:4", positive=True)
    nus = list(sp.symbols("nu_1:4", positive=True)) + [sp.Integer(0)]
    etas = [sp.Integer(0)]
    for hh in hs:
        etas.append(etas[-1] + hh)
    yv = sp.Symbol("y")
    # exact integral of the piecewise-linear interpolant of nu from eta_1 to eta_n, times cos(alpha)
    exact_int = sum(sp.integrate(nus[i] + (nus[i + 1] - nus[i]) * (yv - etas[i]) / hs[i], (yv, etas[i], etas[i + 1]))
                    for i in range(3)) * sp.cos(alpha)
    p62 = P["(62)"].expr(list(hs), nus, 0)
    ratio62 = sp.simplify(p62 / exact_int)
    uses_F = bool(re.search(r"F\(v_j\)", P["(62)"].latex))
    R["62"] = dict(ratio=ratio62, uses_F=uses_F)
    doc.check(Check("(62)", "trapezoidal normal stress",
                    r"\hat N_1 = \cos\alpha\int_{\eta_1}^{\eta_n}\nu_{\mathrm{lin}}\,d\eta = " + L(sp.factor(exact_int)),
                    P["(62)"].latex,
                    f"on a 4-node grid with $\\nu_4 = 0$, printed / exact integral of the piecewise-linear $\\nu$ "
                    f"$= {L(ratio62)}$: the sign is wrong as in (51). The left side writes $F(v_j)$ (found: "
                    f"{uses_F}) for $F_0$.", False))
    R.erratum(
        "13", "(51), (62)", "$\\nu F_0 w^2 = -\\int_\\eta^{\\hat H}\\nu\\cos\\alpha\\,d\\eta$; (62) "
        "$-\\frac12\\cos\\alpha\\sum\\dots$ with $F$",
        "$\\hat N(\\eta) = +\\int_\\eta^{\\hat H}\\nu\\cos\\alpha\\,d\\eta$; $F = F_0$",
        f"(51): $d/d\\eta$ printed / (27) $= {L(R['51']['ratio'])}$; (62)/exact trapezoid integral $= "
        f"{L(R['62']['ratio'])}$; $F(v_j)$ for $F_0$: {tf(R['62']['uses_F'])}.",
        "Collocation: $\\hat N = \\hat N_0 e^{-x}$ is the independent variable, no (51)/(62). §5 scheme: (62) "
        "with the + sign and $F_0$; `printed={'51'}` runs the minus sign (closure at the surface only).")
    # (52)
    dN, dS = C.momentum_equations()
    ok52 = sp.simplify(dS - Wl.tan_a.subs(Wl.tan_a, sp.tan(alpha)) * dN) == 0
    R["52"] = ok52
    doc.check(Check("(52)", "S/N", r"\frac{d\hat S/d\eta}{d\hat N/d\eta} = " + L(sp.simplify(dS / dN))
                    + r",\ \hat S(\hat H) = \hat N(\hat H) = 0", P["(52)"].latex,
                    f"$\\hat S = \\tan\\alpha\\,\\hat N$ solves (27), (28) with (40), (41): {ok52}.", ok52))
    # (53)
    e53 = P["(53)"].expr
    n_, j_ = Pm.n_grid, Pm.j_idx
    first, last = sp.simplify(e53.subs(j_, 1)), sp.simplify(e53.subs(j_, n_))
    h1 = (e53.subs(j_, 2) - e53.subs(j_, 1)).subs(n_, 150)
    hmid = (e53.subs(j_, 76) - e53.subs(j_, 75)).subs(n_, 150)
    R["53"] = dict(first=first, last=last, ratio=sp.N(h1 / hmid))
    doc.check(Check("(53)", "grid", r"\eta_1 = " + L(first) + r",\ \eta_n = " + L(last), P["(53)"].latex,
                    f"end points as required; with $n = 150$, $h_1/h_{{75}} = {fnum(R['53']['ratio'])}$ "
                    f"(dense near both boundaries).", True))
    # (55)-(58)
    T = taylor_second_difference()
    a_ok = sp.simplify(T["a_der"] - P["(56)"].expr) == 0
    c_ratio = sp.factor(sp.simplify(P["(58)"].expr / T["c_der"]))
    b_struct = sp.simplify(P["(57)"].expr - (P["(56)"].expr + P["(58)"].expr + Pm.Q_j)) == 0
    b_der_ok = sp.simplify(T["b_der"] - (T["a_der"] + T["c_der"])) == 0
    demo = _grid_demo()
    R["57"] = dict(a_ok=a_ok, c_ratio=c_ratio, b_struct=b_struct, taylor_der=T["derived"], taylor_pr=T["printed"],
                   demo=demo)
    doc.check(Check("(56)-(58)", "second difference on a non-uniform grid",
                    r"a = " + L(T["a_der"]) + r",\quad c = " + L(T["c_der"]),
                    r"a = " + L(P["(56)"].expr) + r",\quad c = " + L(P["(58)"].expr),
                    f"the derived coefficients come from the flux form $[A_{{j+1/2}}(w_{{j+1}}-w_j)/h_j - "
                    f"A_{{j-1/2}}(w_j-w_{{j-1}})/h_{{j-1}}]/[(h_{{j-1}}+h_j)/2]$, $A = F_3\\hat N$, "
                    f"$A_{{j\\pm1/2}} = (A_j + A_{{j\\pm1}})/2$. $a$ equal: {a_ok}; $c$ printed/derived "
                    f"$= {L(c_ratio)}$; printed $b = a + c + \\hat N_j(\\dots)$ (consistent with (39)): {b_struct}; "
                    f"derived $b - a - c$ from the flux form $= 0$: {b_der_ok}. Taylor expansion on "
                    f"$\\eta_j = f(j\\Delta)$ ($f_1 = f'$, $f_2 = f''$, ...; $w_1, w_2$ and $A_0, A_1$ the "
                    f"$\\eta$-derivatives at $\\eta_j$): operator $-$ $(Aw')'$ "
                    f"$= {L(T['derived'][0])} + {L(T['derived'][1])}\\,\\Delta + O(\\Delta^2)$ for the derived "
                    f"coefficients (second order), and $= {L(T['printed'][0])} + O(\\Delta)$ for the printed ones: "
                    f"an $O(1)$ error wherever the grid is non-uniform ($f'' \\ne 0$) -- inconsistent.", False))
    r57 = R["57"]
    demo = r57["demo"]
    R.erratum(
        "15", "(57), (58)", "$c = (A_j + A_{j+1})/(h_j(h_j + h_{j+1}))$",
        "$c = (A_j + A_{j+1})/(h_j(h_{j-1} + h_j))$ (flux form)",
        f"$a$ equal: {tf(r57['a_ok'])}; $c$ printed/derived $= {L(r57['c_ratio'])}$. Taylor on $\\eta_j = f(j\\Delta)$: "
        f"error derived $O(\\Delta^2)$ (O(1), O($\\Delta$) terms {L(r57['taylor_der'][0])}, {L(r57['taylor_der'][1])}), "
        f"printed ${L(r57['taylor_pr'][0])} + O(\\Delta)$ -- inconsistent. On grid (53), middle-half error: derived "
        f"{ftxt(demo[0][2], 3)} to {ftxt(demo[-1][2], 3)}, printed {ftxt(demo[0][4], 3)} to {ftxt(demo[-1][4], 3)} "
        f"for n = {demo[0][0]} to {demo[-1][0]}.",
        "§5 scheme: the flux-form coefficients; `printed={'57'}` runs the printed ones.")
    doc.p("Numerical confirmation on the grid (53) ($\\hat H = 20$, $A = 1 + \\eta/\\hat H$, $w = \\cos(\\eta/4)$; "
          "max error of the discrete operator over the interior nodes, and over the middle half; at $j = n-1$ "
          "the printed $c$ needs $h_n$, taken as $h_{n-1}$). The printed error does not fall with $n$ (it grows "
          "near the ends, where the grid spacing changes fastest):")
    doc.table(["n", "derived: max", "derived: middle half", "printed: max", "printed: middle half"],
              [[str(rw_[0])] + [f"${fnum(v, 3)}$" for v in rw_[1:]] for rw_ in demo])
    # (59)
    h1s, w1s, w2s = Pm.h1, Pm.w1, Pm.w2
    vx = Wl.u_w
    Cw = sp.Symbol("C_w")
    dw_der = -(Wl.tan_a * vx - sp.Rational(3, 2) * Cw * w1s) / F3s       # derived (50), checked in §3
    ok50, _ = is_zero(dw_der.subs({Cw: Wd.C_w, w1s: w}) - sp.simplify(-Wd.K_wall_over_N / F3s))
    dw_pr = P["(50)"].expr.subs({Pm.S: Wl.tan_a, Pm.N: 1, Pm.v_x: vx, Pm.C_w: Cw, w: w1s})
    p59 = P["(59)"].expr.subs({Pm.F5: F3s, Pm.C_w: Cw, Pm.S: Wl.tan_a, Pm.N: 1, Pm.v_x: vx})

    def normalised(resid):
        """(coefficient of w_1, of w_2, right-hand side) scaled so the right-hand side is tan(a) v_x / F3."""
        e = sp.expand(resid)
        c1, c2_ = e.coeff(w1s), e.coeff(w2s)
        rhs = -(e - c1 * w1s - c2_ * w2s)
        sc = sp.simplify(Wl.tan_a * vx / F3s / rhs)
        return tuple(sp.simplify(sc * q) for q in (c1, c2_, rhs))
    fwd = lambda dw_: (w2s - w1s) / h1s - dw_                  # forward difference at the wall
    nd, npr, np59 = normalised(fwd(dw_der)), normalised(fwd(dw_pr)), normalised(p59)
    R["59"] = dict(derived=nd, printed50=npr, printed59=np59, uses_F5="F_5" in P["(59)"].latex,
                   match_der=[sp.simplify(a_ - b_) == 0 for a_, b_ in zip(nd, np59)],
                   match_p50=[sp.simplify(a_ - b_) == 0 for a_, b_ in zip(npr, np59)], ok50=ok50)
    rows = [["derived (50), forward difference"] + [f"${L(v)}$" for v in nd],
            ["printed (50), forward difference"] + [f"${L(v)}$" for v in npr],
            ["printed (59), F_5 -> F_3"] + [f"${L(v)}$" for v in np59]]
    doc.check(Check("(59)", "discrete energy boundary condition",
                    r"\left[\frac{3C_w}{2F_3} + \frac{1}{h_1}\right] w_1 - \frac{1}{h_1} w_2 = \frac{\hat v_x}{F_3}"
                    r"\tan\alpha", P["(59)"].latex,
                    f"(59) names $F_5$ (found: {R['59']['uses_F5']}); no $F_5$ is defined, $F_3$ is meant. Written "
                    f"as $c_1 w_1 + c_2 w_2 = (\\hat v_x/F_3)\\tan\\alpha$ (forward difference for $w'_w$), the "
                    f"coefficients ($c_1$, $c_2$, right side) of printed (59) match the discretised derived (50): "
                    f"{R['59']['match_der']}, and the discretised printed (50): {R['59']['match_p50']}. (59) "
                    f"agrees with neither: it has the $w_1$ coefficient of the derived (50) and the $w_2$ "
                    f"coefficient of the printed one.", False))
    r59 = R["59"]
    R.erratum(
        "12", "(59)", "$[\\frac{3C_w}{2F_5} + \\frac{1}{h_1}]w_1 + \\frac{1}{h_1}w_2 = \\frac{\\hat v_x}{F_5}\\frac{\\hat S}{\\hat N}$",
        "$[\\frac{3C_w}{2F_3} + \\frac{1}{h_1}]w_1 - \\frac{1}{h_1}w_2 = \\frac{\\hat v_x}{F_3}\\frac{\\hat S}{\\hat N}$",
        f"$F_5$ used: {tf(r59['uses_F5'])} (undefined). Coefficients ($w_1$, $w_2$, rhs) match the discretised "
        f"derived (50): {', '.join(map(tf, r59['match_der']))}; the discretised printed (50): "
        f"{', '.join(map(tf, r59['match_p50']))}.",
        "Collocation: the wall condition on $q$ is the derived (50). §5 scheme (`bvp_chute.studies.paper_scheme`): "
        "the derived discretisation; `printed={'59'}` runs the printed sign on $w_2$ (with $F_3$ for $F_5$).")
    doc.table(["discretisation", "coefficient of w_1", "coefficient of w_2", "right-hand side"], rows,
              [0.28, 0.24, 0.2, 0.24])
    # (60)
    k3_0 = limit_nu0(rd.k3)
    ok60 = sp.simplify(rd.N_hat * rd.F3 - rd.k3 * w**2) == 0
    R["60"] = dict(k3_0=k3_0, ok=ok60)
    doc.check(Check("(60)", "free-surface condition", r"\hat K = -F_3\hat N w' = -k_3 w^2 w',\quad k_3(0) = "
                    + L(k3_0[1]), P["(60)"].latex,
                    f"$\\hat N F_3 = k_3 w^2$: {ok60}; $k_3$ is finite and non-zero at $\\nu = 0$, so $\\hat K = 0$ "
                    "with $w > 0$ means $w' = 0$, as §4.1 says; (60) is its first-order one-sided form. Consistent.",
                    ok60))
    # (61)
    g2a, g2b = sp.symbols("g_{2a} g_{2b}", real=True)
    lim61 = {}
    for name, (bb0, bb1, bb2) in Wl.B_READINGS.items():
        G2nu = g2a + g2b * bb0 * (1 + bb1 * nu * chi + bb2 / (nu * chi))
        term = (3 * nu * rd.F0 * G2nu / (2 * rd.F1)).subs(chi, 1)
        lim61[name] = sp.simplify(sp.limit(term, nu, 0))
    R["61"] = dict(lims=lim61)
    # numbers for the wall cases (inverse reading)
    inputs, outputs = Sy.wall_constants()
    fwc = sp.lambdify(inputs, outputs)
    vals = []
    for lab, dh, sh, rr, rrw, mm, mmw, _ in WALL_CASES:
        st, G1v, Cwv, g2av, g2bv = fwc(float(sh), float(dh), float(rrw), float(mmw), 2.0, 1.0, 1.0)
        v_ = lim61["inverse"].subs({g2a: g2av, g2b: g2bv, r: rr, mu: mm})
        vals.append((lab, float(v_)))
    R["61"]["inverse_values"] = vals
    doc.check(Check("(61)", "slip velocity in the iteration",
                    r"\hat v_x = \frac{2w_1}{3G_1}\left[1 - \frac{3\nu_1F_0(\nu_1)}{2F_1(\nu_1)}G_2(\nu_1)\right]"
                    r"\tan\alpha\quad\text{(49) at the wall node 1}", P["(61)"].latex,
                    "(61) evaluates $\\nu$, $F_0$, $F_1$ at the free-surface node $n$ where (49) has the wall "
                    "values. At $\\nu_n = 0$ the bracketed term $3\\nu F_0G_2/(2F_1)$ tends to: "
                    + "; ".join(f"`{k}` ${L(xi_form(v))}$" for k, v in lim61.items())
                    + ". So for `linear`/`sqrt2_up` the printed (61) drops $G_2$ entirely; for `inverse` "
                      "($B \\propto 1/(\\nu\\chi)$) a finite $B$-part survives: "
                    + ", ".join(f"case {lab} {ftxt(v)}" for lab, v in vals) + " (cases listed in §7).", False))
    r61 = R["61"]
    R.erratum(
        "14", "(61)", "$\\nu_n F_0(\\nu_n)/F_1(\\nu_n)$ (free-surface node $n$)", "wall values, node 1 (as (49))",
        "at $\\nu_n = 0$ the $G_2$ term tends to " + ", ".join(f"`{k}` ${L(xi_form(v))}$" for k, v in r61["lims"].items())
        + ": $G_2$ dropped for `linear`/`sqrt2_up`; for `inverse` a finite $B$-part survives ("
        + ", ".join(f"{lab} {ftxt(v)}" for lab, v in r61["inverse_values"]) + ").",
        "Slip BC at $x = 0$ with the wall $\\nu$ (derived (49)); §5 scheme: node 1, `printed={'61'}` runs node $n$.")
    R.erratum(
        "N2", "(61) with `inverse`", "(61) at $\\nu_n = 0$", "-",
        "refines 14: with $B \\propto 1/(\\nu\\chi)$ the printed (61) keeps $3F_0(0)g_{2b}b_0b_2/(2F_1(0))$ "
        "instead of dropping $G_2$ (" + ", ".join(f"{lab} {ftxt(v)}" for lab, v in r61["inverse_values"]) + ").",
        "As 14.")
    # (63)-(65)
    th = {n: re.findall(r"\\Theta_(\w)", P[n].latex)[0] for n in ("(64)", "(65)")}
    R["65"] = th
    doc.check(Check("(63)-(65)", "relaxation", r"\Theta_w,\ \Theta_\nu,\ \Theta_{v_x}\ \text{(three coefficients)}",
                    P["(64)"].latex + r";\quad " + P["(65)"].latex,
                    f"subscripts parsed from the printed (64), (65): {th['(64)']}, {th['(65)']} -- the same symbol "
                    f"for two relaxation coefficients (presumably $\\Theta_{{v_x}}$ in (65)). No effect on the "
                    f"solution.", th["(64)"] != th["(65)"]))
    R.erratum(
        "16a", "(65)", "$\\Theta_v$ (same as (64))", "a separate $\\Theta_{v_x}$",
        f"subscripts parsed: (64) {R['65']['(64)']}, (65) {R['65']['(65)']}.", "§5 scheme: `PaperOptions.theta_w` for (63), `theta_v` for both (64) and (65), as printed.")
