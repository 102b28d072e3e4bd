"""The unsteady, streamwise-uniform balances of the model, in the mass coordinate.

The steady problem of §4 is one member of a family: fields that depend on the height y and the time t
only (streamwise uniform), u = (u(y, t), v(y, t), 0), k(y, t), nu(y, t).  Here the balances (1)-(3) are
written for these fields from the same laws (4)-(12) (:func:`symbolic.constitutive.stated_laws`, the
one statement the steady reduction uses too), in the scalings (26) with time in (d/g)^(1/2), and then in
the *mass coordinate*

    m(eta, t) = int_eta^inf nu d eta'   (the material above a point, per unit area, in rho_0 d),

a Lagrangian coordinate: a material layer keeps its m, the free surface is m = 0 at every time and
the wall is m = M, the holdup.  With d/d eta = -nu d/dm and the time derivative at fixed m the
material one, the balances are (all derived below, :func:`balances`):

    nu_t = nu^2 v_m                                    (1)
    u_t  = sin(alpha) - S_m                            (2), streamwise
    v_t  = -cos(alpha) + Pi_m                          (2), normal
    (w^2)_t = K_m + P - Pi ... (written out below)     (3)

with S = tau_xy, Pi = -tau_yy (the compressive normal stress; it is N = nu F0 w^2 (30) when v = 0),
K the upward fluctuation-energy flux.  In the mass coordinate

    Pi = G w^2 + (4/3) F1 w nu v_m,     S = -F1 w nu u_m,     K = k3 w^2 nu w_m - k_cg w^3 nu nu_m,

G = nu F0, k3 = nu F0 F3 (finite at nu = 0), and the energy balance per unit mass

    2 w w_t = K_m + F1 w nu u_m^2 + Pi v_m - F0 F2 w^3.

Every coefficient of the m-derivatives carries a factor nu: at the free surface (nu = 0) the
balances degenerate and need no condition but nu = 0 itself (which the mass balance keeps, and
which makes Pi, S and K vanish there: (40), (41)).  At the wall, m = M: v = 0 and the wall's two
conditions, its slip and its energy flux, with the local stress ratio S_w/Pi_w where the steady
conditions have tan(alpha) (S/N = tan(alpha) holds only in a steady state, (52)).

The form switches of the steady system carry over: the bulk ones through the coefficients, q_sign
through the wall flux, and ``shear_54`` (the shear rate of (54), F0 dropped) as the momentum balance's
stress S = -F1 f w nu u_m with f = 1 - shear_54 + shear_54 F0, while the energy balance keeps the
production of (38)/(39), S^2/(F1 w nu) = F1 f^2 w nu u_m^2: the same split the steady system makes,
so that the steady states of these balances are exactly those of the steady system of each reading.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import constitutive as C
from . import system as S
from . import walls as Wa
from .constitutive import nu

# the fields' m-derivatives and the time derivatives at fixed m (the material ones)
w = sp.Symbol("w", positive=True)
nu_m, v_m, u_m, w_m = sp.symbols("nu_m v_m u_m w_m", real=True)
nu_t, v_t, u_t, w_t = sp.symbols("nu_t v_t u_t w_t", real=True)
v = sp.Symbol("v", real=True)
# the m-derivatives of the three fluxes, opaque in the balances
Pi_m, S_m, K_m = sp.symbols("Pi_m S_m K_m", real=True)
sin_a, cos_a, tan_a = sp.symbols("sin_a cos_a tan_a", positive=True)
#: the variables the local terms depend on (the fields u and v enter only through their gradients)
VARS = (nu, w, nu_m, v_m, u_m, w_m)
VAR_NAMES = ("nu", "w", "nu_m", "v_m", "u_m", "w_m")
#: the local terms the collocation assembles: the three fluxes and the four sources
TERM_NAMES = ("Pi", "S", "K", "src_nu", "src_v", "src_u", "src_e")
#: the variables of the wall conditions: wall values of u, nu, w and of the fluxes S, Pi, K
WALL_VARS_NAMES = ("u", "nu", "w", "S", "Pi", "K")


@dataclass(frozen=True)
class Eulerian:
    """The laws for the fields (u(y,t), v(y,t), 0), k, nu, non-dimensional (26), in eta = y/d and
    (DU, DV, DW, DNU) = d/deta of (u, v, w, nu): the stresses, the flux and the rates of (3)."""

    Pi: sp.Expr          # -tau_yy / (rho_0 d g)
    S: sp.Expr           # tau_xy / (rho_0 d g)
    K: sp.Expr           # K_y / (rho_0 (dg)^(3/2))
    production: sp.Expr  # tau_ji du_i/dx_j, scaled like eps_hat: S DU - Pi DV
    dissipation: sp.Expr  # rho eps, scaled (32)
    DV: sp.Symbol


@lru_cache(maxsize=None)
def eulerian(switched: bool = False) -> Eulerian:
    """The stress (7) and flux (11) for the unsteady, streamwise-uniform fields, non-dimensional.

    As :func:`symbolic.constitutive.reduce_laws` but with the normal velocity v(y, t): grad u has
    du/dy at (x, y) and dv/dy at (y, y), and div u = dv/dy is not zero, so the isotropic rate term of
    (7) (:func:`symbolic.constitutive.stress`) enters the normal stress."""
    d, g, rho0 = C.d, C.g, C.rho0
    DV = sp.Symbol("dv", real=True)
    s_dg = sp.sqrt(d * g)
    grad = sp.zeros(3, 3)
    grad[0, 1] = s_dg * C.DU / d
    grad[1, 1] = s_dg * DV / d
    law = C.stated_laws(switched)
    tau = C.stress(law, grad)
    s_stress, s_flux = rho0 * d * g, rho0 * (d * g) ** sp.Rational(3, 2)

    def nd(e, s):
        return sp.simplify(sp.powsimp(sp.expand_power_base(e / s, force=True), force=True))

    prod = nd(tau[0, 1] * grad[0, 1] + tau[1, 1] * grad[1, 1], s_flux / d)
    return Eulerian(Pi=nd(-tau[1, 1], s_stress), S=nd(tau[0, 1], s_stress), K=nd(law["K_y"], s_flux),
                    production=prod, dissipation=nd(law["rho"] * law["eps"], s_flux / d), DV=DV)


@dataclass(frozen=True)
class Balances:
    """The balances in the mass coordinate (module docstring), as derived."""

    Pi: sp.Expr
    S: sp.Expr
    K: sp.Expr
    rates: dict          # name of the field -> its material rate (u_t, v_t, nu_t, (w^2)_t)
    eulerian: Eulerian


@lru_cache(maxsize=None)
def balances(switched: bool = False) -> Balances:
    """(1)-(3) for the streamwise-uniform fields, in the mass coordinate, derived.

    Eulerian, per unit volume (b = (sin alpha, -cos alpha) in g):

        nu_t|eta + (nu v)_eta = 0,
        nu (u_t|eta + v u_eta) = S_eta + nu sin(alpha),
        nu (v_t|eta + v v_eta) = -Pi_eta - nu cos(alpha),
        nu ((w^2)_t|eta + v (w^2)_eta) = -K_eta + (S u_eta - Pi v_eta) - eps.

    With f_eta = -nu f_m and f_t|eta = f_t|m + v nu f_m (d m/dt|eta = nu v, the mass flux through a
    fixed level), each is solved for the material rate f_t|m: SymPy does the algebra; the gradients
    of the fluxes stay opaque (Pi_m, S_m, K_m), the fluxes and the rates are written in m-gradients.
    """
    E = eulerian(switched)
    to_m = {C.DU: -nu * u_m, E.DV: -nu * v_m, C.DW: -nu * w_m, C.DNU: -nu * nu_m, C.W: w}
    Pi, Sx, K = (sp.simplify(e.subs(to_m)) for e in (E.Pi, E.S, E.K))
    prod = sp.simplify(E.production.subs(to_m))
    eps = sp.simplify(E.dissipation.subs(to_m))
    T_m = 2 * w * w_m
    T_t = sp.Symbol("T_t", real=True)
    # Eulerian rates in terms of material ones: f_t|eta = f_t|m + v nu f_m, f_eta = -nu f_m
    eqs = {
        "nu": sp.Eq((nu_t + v * nu * nu_m) + (-nu) * (nu * v_m + v * nu_m), 0),
        "u": sp.Eq(nu * ((u_t + v * nu * u_m) + v * (-nu * u_m)), -nu * S_m + nu * sin_a),
        "v": sp.Eq(nu * ((v_t + v * nu * v_m) + v * (-nu * v_m)), nu * Pi_m - nu * cos_a),
        "T": sp.Eq(nu * ((T_t + v * nu * T_m) + v * (-nu * T_m)), nu * K_m + prod - eps),
    }
    rates = {}
    for name, sym in (("nu", nu_t), ("u", u_t), ("v", v_t), ("T", T_t)):
        sol = sp.solve(eqs[name], sym)
        if len(sol) != 1:
            raise RuntimeError(f"the {name} balance does not give one material rate: {sol}")
        rates[name] = sp.expand(sol[0])
    if v in set().union(*(e.free_symbols for e in rates.values())):
        raise RuntimeError("a material rate still depends on v: the mass coordinate did not absorb the convection")
    return Balances(Pi=Pi, S=Sx, K=K, rates=rates, eulerian=E)


def steady_check() -> dict:
    """The balances at rest in v (v = 0, every rate 0) are the steady system (27)-(29): returns the
    residuals, each 0 (SymPy), of Pi = N (30), Pi_m = cos(alpha) against (27), S_m = sin(alpha)
    against (28), and the energy balance against (29), with d/deta = -nu d/dm."""
    B = balances()
    red = C.reduce_laws()
    at_rest = {v_m: 0}
    out = {
        "Pi = N (30)": sp.simplify(B.Pi.subs(at_rest) - red.N_hat.subs(C.W, w)),
        "(27)": sp.simplify(sp.solve(B.rates["v"], Pi_m)[0] * (-nu) - (-nu * cos_a)),
        "(28)": sp.simplify(sp.solve(B.rates["u"], S_m)[0] * (-nu) - (-nu * sin_a)),
    }
    # (29): dK/deta - S du/deta + eps = 0 with dK/deta = -nu K_m, du/deta = -nu u_m
    K_m_steady = sp.solve(B.rates["T"].subs(at_rest), K_m)[0]
    lhs29 = -nu * K_m_steady - red.S_hat.subs({C.W: w, C.DU: -nu * u_m}) * (-nu * u_m) + red.eps_hat.subs(C.W, w)
    out["(29)"] = sp.simplify(lhs29)
    return out


# ---------------------------------------------------------------------------------------------
# the factored terms the generated code evaluates (the coefficients as opaque functions of nu)
# ---------------------------------------------------------------------------------------------
shear_54 = S.shear_54
cg_flux = S.cg_flux


@lru_cache(maxsize=None)
def factored_terms():
    """The fluxes and sources of the collocation (TERM_NAMES) in the opaque coefficients, with the
    form switches; checked against :func:`balances` (derived laws, shear_54 = 0, both flux options).

    Returns (exprs, jac): exprs the 7 terms, jac the 7 x 6 Matrix of their derivatives in VARS.
    k3 = nu F0 F3 and nu k_cg are written out in (nu, chi) (both are finite at nu = 0, where the
    opaque F3 and k_cg are not), so that the terms can be evaluated at the free surface."""
    c = S.COEFFICIENT_SYMBOLS
    defs = S.build_factored().definitions
    G, F0, F1, F2 = c["G"], c["F0"], c["F1"], c["F2"]
    k3 = sp.Symbol("k3_w", positive=True)       # stands for the written-out k3 while checking
    kcg_nu = sp.Symbol("kcg_nu", real=True)      # nu k_cg, written out
    f = 1 - shear_54 + shear_54 * F0
    Pi = G * w**2 + sp.Rational(4, 3) * F1 * w * nu * v_m
    Sx = -F1 * f * w * nu * u_m
    K = k3 * w**2 * nu * w_m - cg_flux * kcg_nu * w**3 * nu_m
    src = (nu**2 * v_m, -cos_a, sin_a, F1 * f**2 * w * nu * u_m**2 + Pi * v_m - F0 * F2 * w**3)
    # check against the derivation (derived laws; f = 1)
    B = balances(switched=False)
    red = C.reduce_laws()
    sub = {G: nu * red.F0, F0: red.F0, F1: red.F1, F2: red.F2, k3: red.k3, shear_54: 0,
           kcg_nu: sp.simplify(nu * red.K_cg / (C.W**3 * C.DNU))}
    checks = {"Pi": Pi - B.Pi, "S": Sx - B.S, "K (with the flux)": K.subs(cg_flux, 1) - B.K,
              "nu_t": src[0] - B.rates["nu"], "u_t": src[2] - S_m - B.rates["u"],
              "v_t": src[1] + Pi_m - B.rates["v"], "(w^2)_t": src[3] + K_m - B.rates["T"].subs(cg_flux, 1)}
    for name, e in checks.items():
        if sp.simplify(sp.expand(e.subs(sub))) != 0:
            raise RuntimeError(f"the factored {name} differs from the derivation: {sp.simplify(e.subs(sub))}")
    # k3 and nu k_cg written out (switched) in (nu, chi): factored_d_nu takes chi' as dchi_dnu
    full = {k3: defs["k3"], kcg_nu: sp.simplify(defs["k_cg"] * nu)}
    exprs = [e.subs(full) for e in (Pi, Sx, K, *src)]
    J = sp.zeros(len(exprs), len(VARS))
    for i, e in enumerate(exprs):
        for j, x in enumerate(VARS):
            J[i, j] = sp.factor_terms(S.factored_d_nu(e) if x is nu else sp.diff(e, x))
    exprs = [sp.factor_terms(e) for e in exprs]
    return exprs, J


@lru_cache(maxsize=None)
def wall_terms(name: str):
    """The wall ``name``'s two conditions at m = M in the unsteady balances, as residuals in
    (u, nu, w, S, Pi, K) at the wall (WALL_VARS_NAMES), and their 2 x 6 Jacobian (nu through the
    coefficients): r_slip = u - u_w(nu, w; S/Pi) and r_energy = K - Pi q_w(u, w, nu; S/Pi), the steady
    conditions with the stress ratio S/Pi where (52) put tan(alpha).  None for a wall that leaves
    the slip free (its momentum condition fixes S/Pi, not u: not covered)."""
    V = S.build_wall(name)
    if not V.conditions.slip_determined:
        return None
    Sw, Piw, Kw, uw = sp.symbols("S Pi K u", real=True)
    ratio = Sw / Piw
    slip = V.slip.subs(Wa.w, w).subs(tan_a, ratio)
    flux = V.flux.subs({Wa.w: w, Wa.U_W: uw}).subs(tan_a, ratio)
    if tan_a in (slip.free_symbols | flux.free_symbols):
        raise RuntimeError(f"the {name} wall's conditions keep tan(alpha) beside S/N")
    res = [uw - slip, Kw - Piw * flux]
    wv = (uw, nu, w, Sw, Piw, Kw)
    J = sp.zeros(2, 6)
    for i, e in enumerate(res):
        for j, x in enumerate(wv):
            J[i, j] = S.factored_d_nu(e) if x is nu else sp.diff(e, x)
    return [sp.factor_terms(e) for e in res], J.applyfunc(sp.factor_terms), wv


__all__ = ["Balances", "Eulerian", "TERM_NAMES", "VARS", "VAR_NAMES", "WALL_VARS_NAMES", "balances", "eulerian",
           "factored_terms", "steady_check", "wall_terms"]
