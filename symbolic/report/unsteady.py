"""§6, continued: the unsteady, streamwise-uniform balances in the mass coordinate
(:mod:`symbolic.unsteady`), what linear stability and the model's transient integrate."""
from __future__ import annotations

import sympy as sp

from .. import constitutive as C
from .. import system as Sy
from .. import unsteady as U
from .checks import L, is_zero
from .doc import Doc, Results


def section_unsteady(doc: Doc, R: Results):
    B = U.balances()
    E = B.eulerian
    red = C.reduce_laws()
    nu, w = C.nu, U.w
    doc.h("The unsteady balances: stability and the model's transient", 3)
    doc.p("The steady problem of §4 is the rest state of a family: fields that depend on the height and the "
          "time only (streamwise uniform), $\\mathbf u = (u(y,t), v(y,t), 0)$, $k(y,t)$, $\\nu(y,t)$. The balances "
          "(1)-(3) for these fields follow from the same laws (4)-(12) (`constitutive.stated_laws`, the one "
          "statement the steady reduction uses too), with time in $(d/g)^{1/2}$. The normal velocity $v$ adds to "
          "the velocity gradient its $(y, y)$ entry, and $\\nabla\\cdot\\mathbf u = \\partial v/\\partial y \\ne 0$, "
          "so the isotropic rate term of (7) enters the normal stress. As printed, that term is "
          "$\\tfrac23\\rho k^{1/2}\\,\\partial u_k/\\partial x_k$, which is not a stress (erratum N1); with "
          "$\\beta = \\beta_0 f_1$ (9) in place of $\\rho$ the deviatoric stress "
          "$\\beta k^{1/2}(\\nabla\\mathbf u + \\nabla\\mathbf u^T - \\tfrac23\\nabla\\cdot\\mathbf u\\,\\mathbf I)$ is "
          "traceless (no bulk viscosity), the reading used. In $\\eta$, with $\\hat v' = \\partial\\hat v/\\partial\\eta$, "
          "$\\Pi = -\\hat\\tau_{yy}$, $\\hat S = \\hat\\tau_{xy}$:")
    doc.eq("\\Pi = " + L(E.Pi))
    extra = sp.simplify(E.Pi - red.N_hat - (-sp.Rational(4, 3) * red.F1 * C.W * E.DV))
    ok_pi, how_pi = is_zero(extra)
    doc.p(f"that is, $\\Pi = \\nu F_0 w^2 - \\tfrac43 F_1 w\\,\\hat v'$ ({'checked' if ok_pi else 'CHECK FAILED'}: "
          f"{how_pi}); $\\hat S$ and $\\hat K$ are those of (31), (33) with the concentration-gradient term of (11).")
    doc.p("The mass coordinate $m(\\eta, t) = \\int_\\eta^\\infty \\nu\\,d\\eta'$ (material above a point, in "
          "$\\rho_0 d$) is Lagrangian: a layer keeps its $m$, the free surface is $m = 0$ and the wall $m = M$, the "
          "holdup, at every time. With $\\partial_\\eta = -\\nu\\,\\partial_m$ and $\\partial_t|_\\eta = \\partial_t|_m "
          "+ \\nu v\\,\\partial_m$ (the mass flux through a fixed level), SymPy solves each Eulerian balance for the "
          "material rate (`unsteady.balances`); the convection drops out (the rates contain no $v$):")
    names = {"nu": "\\nu_t", "u": "u_t", "v": "v_t"}
    for k, n in names.items():
        doc.eq(n + " = " + L(B.rates[k]))
    eps_m = sp.simplify(E.dissipation.subs(C.W, w) / nu)
    ok_T, how_T = is_zero(B.rates["T"] - (U.K_m - B.S * U.u_m + B.Pi * U.v_m - eps_m))
    R["unsteady_energy"] = ok_T
    doc.eq("(w^2)_t = \\hat K_m - \\hat S\\,u_m + \\Pi\\,v_m - \\hat\\epsilon/\\nu")
    doc.p(f"(the last {'checked against the solved rate' if ok_T else 'DIFFERS from the solved rate'}: {how_T}; "
          "$-\\hat S u_m = \\hat S\\,\\partial_\\eta\\hat u/\\nu$ is the shear production, $\\Pi v_m$ the work of "
          "compression, $\\hat\\epsilon$ of (32))")
    doc.p("with, in $m$-gradients,")
    doc.eq("\\Pi = " + L(B.Pi) + ",\\qquad \\hat S = " + L(B.S))
    doc.eq("\\hat K = " + L(B.K))
    chk = U.steady_check()
    R["unsteady_at_rest"] = all(v == 0 for v in chk.values())
    doc.p("At rest in the normal direction ($v = 0$, every rate 0) these are the steady system: "
          + ", ".join(f"{k} {'recovered' if v == 0 else 'NOT recovered (' + str(v) + ')'}" for k, v in chk.items())
          + " (`unsteady.steady_check`). Written in the coefficients of §6, which the generated code evaluates "
          "(`unsteady.factored_terms`, checked there against these expressions), $G = \\nu F_0$, "
          "$k_3 = \\nu F_0 F_3$:")
    c = Sy.COEFFICIENT_SYMBOLS
    doc.eq("\\Pi = G w^2 + \\tfrac43 F_1 w\\,\\nu\\,v_m,\\quad \\hat S = -F_1 f w\\,\\nu\\,u_m,\\quad "
           "\\hat K = k_3 w^2\\nu\\,w_m - c_g (\\nu k_{cg}) w^3 \\nu_m,")
    doc.eq("2 w\\,w_t = \\hat K_m + F_1 f^2 w\\,\\nu\\,u_m^2 + \\Pi\\,v_m - F_0 F_2 w^3,\\qquad f = 1 - s_{54} + s_{54} F_0.")
    doc.p("The shear-rate switch of §7 ($s_{54}$ = 1: the velocity of (54), $F_0$ dropped) enters as the stress of "
          "the momentum balance, $F_1 f w\\,\\partial_\\eta\\hat u$, while the energy balance keeps the production of "
          "(38)/(39), $\\hat S^2/(F_1 w\\nu)$ per unit mass: the split the steady system makes, so that the rest "
          "states of these balances are the steady states of each reading. The other switches act through the "
          "coefficients and the wall flux.")
    doc.p("The free surface. Every coefficient of an $m$-derivative carries a factor $\\nu$, and $\\nu \\to 0$ as "
          "$m \\to 0$: the balances degenerate there and need one condition only, $\\nu = 0$ at $m = 0$, which the "
          "mass balance keeps ($\\nu_t = \\nu^2 v_m$) and which makes $\\Pi$, $\\hat S$, $\\hat K$ vanish there, (40) "
          "and (41). The wall, $m = M$: $v = 0$ and the scene's two wall conditions of §6 (walls) with the local "
          "stress ratio $\\hat S_w/\\Pi_w$ where the steady ones have $\\tan\\alpha$ ((52) holds only at rest): "
          "$r_1 = \\hat u_w - u_w(\\nu_w, w_w; \\hat S_w/\\Pi_w)$, $r_2 = \\hat K_w - \\Pi_w\\,q_w(\\hat u_w, w_w, \\nu_w; "
          "\\hat S_w/\\Pi_w)$ (`unsteady.wall_terms`). A wall that leaves the slip free (Jenkins' sliding wall) fixes "
          "$\\hat S_w/\\Pi_w$ instead and is not covered.")
    # the Kelvin-Voigt continuum: a density perturbation held at one level
    dnu, dvm = sp.symbols("delta_nu delta_v_m")
    Gp, F1 = c["dG_dnu"], c["F1"]
    dPi = Gp * w**2 * dnu + sp.Rational(4, 3) * F1 * w * nu * dvm
    dvm_held = sp.solve(sp.Eq(dPi, 0), dvm)[0]
    s_loc = sp.simplify(nu**2 * dvm_held / dnu)
    R["s_loc"] = s_loc
    doc.p("Linear stability. About a steady state the balances are $B\\,\\dot q = J q$ (collocated on Chebyshev "
          "points in $m$, `bvp_chute/solve/unsteady.py`; $B$ = 1 on the rows of $\\nu, v, u$, $2w$ on those of $w$, "
          "0 on the four algebraic rows). The normal balance is a Kelvin-Voigt system: "
          "$\\nu_t = \\nu^2 v_m$, $v_t = \\Pi_m$ with $\\Pi$ elastic in $\\nu$ and viscous in $v_m$. A density "
          "perturbation held at one level ($\\delta\\Pi = 0$ there) relaxes at the local rate")
    doc.eq("s_\\mathrm{loc}(m) = \\frac{\\nu^2\\,\\delta v_m}{\\delta\\nu}\\Big|_{\\delta\\Pi = 0} = " + L(s_loc)
           + " \\le 0,")
    doc.p("and, as for any Kelvin-Voigt system, the range of $s_\\mathrm{loc}$ over the column is an essential "
          "spectrum. It tends to 0 at the free surface ($\\nu \\to 0$, $G' \\to F_0(0)$): perturbations confined to "
          "the dilute top decay ever more slowly, at no positive rate. A grid samples this continuum at its nodes, "
          "so those eigenvalues move with the grid; the discrete eigenvalues converge with it and decide stability. "
          "`bvp_chute.studies.stability` separates the two (an eigenvalue is discrete when it changes by less than "
          "$10^{-3}$ over every refinement) and reports the continuum's interval beside the growth rate.")

