"""Constitutive laws of §2 of Cao, Ahmadi & Massoudi (1996) and their reduction to §4.

Everything here is SymPy.  The laws are written *as stated* in equations (4)-(12);
the non-dimensional forms (26)-(33) and the functions F0..F3 of (34)-(37) are then
*derived* by substituting the steady, fully developed fields (24) and the scalings
(26), never typed in.  The printed forms live in :mod:`symbolic.printed` and are
compared with these in the report.

The radial distribution chi(nu) stays an opaque symbol here; the closures that give it a
form are in :mod:`symbolic.closures`.  The concentration-gradient part of the energy flux
(11) is kept apart (``Reduction.K_cg``) so that the system can switch it.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

# ---------------------------------------------------------------------------
# Symbols
# ---------------------------------------------------------------------------
nu, z = sp.symbols("nu z", positive=True)          # volume fraction, packing gap 1 - nu/nu_m
r, mu = sp.symbols("r mu", positive=True)          # particle restitution, friction
alpha = sp.symbols("alpha", positive=True)         # inclination
NU_M = sp.Rational(644, 1000)                      # nu_m of (6)
ALPHA0 = sp.Rational(3908, 1000)                   # alpha_0 of (5)
BETA0_COEF = sp.Rational(853, 10000)               # beta_0 / (rho_0 d) of (9)
F3_PRINTED_COEF = sp.Rational(1422, 10000)         # the coefficient of F3 as (37) prints it

# Selectors between the derived bulk laws and the computable forms (34), (37) print: 0 gives the
# derived law, 1 the printed form (numbers of the generated code, see ``reduce_laws(switched=True)``)
f0_mu = sp.Symbol("f0_mu", nonnegative=True)            # 1: 4 mu chi in P and F0, as (34) prints
f3_nu = sp.Symbol("f3_nu", nonnegative=True)            # 1: nu chi for nu^2 chi in kappa's bracket, as (37)
f3_rounded = sp.Symbol("f3_rounded", nonnegative=True)  # 1: F3's coefficient 0.1422 as (37) prints
BULK_SWITCHES = (f0_mu, f3_nu, f3_rounded)
#: the derived value of each selector
BULK_DERIVED = {f0_mu: 0, f3_nu: 0, f3_rounded: 0}

# dimensional quantities used only in the reduction
rho0, d, g = sp.symbols("rho_0 d g", positive=True)
y, eta = sp.symbols("y eta", real=True)


# ---------------------------------------------------------------------------
# Laws (4)-(12) as stated, and their reduction (24)-(33)
# ---------------------------------------------------------------------------
chi = sp.Symbol("chi", positive=True)     # chi kept opaque while reducing; variants substitute it
W = sp.Symbol("w", positive=True)
DW, DNU, DU = sp.symbols("dw dnu du", real=True)   # w, dw/deta, dnu/deta, du/deta


@dataclass(frozen=True)
class Reduction:
    """Laws (4)-(12) after substituting the fully developed fields (24) and scalings (26).

    Expressions are in ``nu``, ``chi`` (opaque), ``r``, ``mu``, ``alpha`` and the local
    field values ``w``, ``dw`` (= dw/deta), ``dnu``, ``du`` (= du_hat/deta).  All
    non-dimensional as in (26).
    """

    N_hat: sp.Expr       # normal stress N = -tau_yy = P, over rho_0 d g
    S_hat: sp.Expr       # shear stress S = tau_xy, over rho_0 d g
    eps_hat: sp.Expr     # rho eps over rho_0 (dg)^{3/2} / d
    K_hat: sp.Expr       # K_y over rho_0 (dg)^{3/2}, concentration-gradient term included
    K_cg: sp.Expr        # the concentration-gradient part of K_hat alone
    production: sp.Expr  # tau_xy du/dy, scaled like eps_hat
    body_x: sp.Expr      # rho b_x / (rho_0 g): the momentum balances read dS/deta = -body_x ...
    body_y: sp.Expr      # ... and dN/deta = body_y (see `momentum_equations`)
    F0: sp.Expr
    F1: sp.Expr
    F2: sp.Expr
    F3: sp.Expr
    k3: sp.Expr          # nu F0 F3 = 0.1422.. (1+r^2)(chi^-1 + 4.8 nu + 12.12 nu^2 chi): finite at nu -> 0


def stated_laws(switched: bool = False) -> dict:
    """The laws (4)-(12) as stated, at a point, dimensional: the local fields are k = d g w^2, its
    y-gradient 2 g w dw (dw = dw/deta) and the y-gradient of nu, dnu/d; the symbols are those of
    :class:`Reduction`.  ``switched`` as in :func:`reduce_laws`.  Returns rho, eps (4)-(5), P (8),
    beta (9)-(10), kappa (12), the energy flux K_y of (11) and its concentration-gradient part K_cg,
    and k (one statement for the steady reduction and the unsteady one, :mod:`symbolic.unsteady`)."""
    k_loc = d * g * W**2
    dk_dy = d * g * 2 * W * DW / d
    dnu_dy = DNU / d
    rho = rho0 * nu
    # (5), (4)
    a0 = ALPHA0 * nu * (1 + r) * (1 - r + 2 * mu) / d
    eps = a0 * chi * k_loc ** sp.Rational(3, 2)
    # (8)-(10)
    coll = (1 - f0_mu) * nu + f0_mu * mu if switched else nu
    P = sp.Rational(1, 3) * rho * k_loc * (2 * (1 + 4 * coll * chi) + (1 + r) * (1 - r + 2 * mu))
    beta0 = BETA0_COEF * rho0 * d
    f1 = 1 / chi + sp.Rational(32, 10) * nu + sp.Rational(1218, 100) * nu**2 * chi
    beta = beta0 * f1
    # (12), (11)
    last = nu * chi * ((1 - f3_nu) * nu + f3_nu) if switched else nu**2 * chi
    kcoef = sp.Rational(5, 6) * beta0
    if switched:
        kcoef = (1 - f3_rounded) * kcoef + f3_rounded * F3_PRINTED_COEF / 2 * rho0 * d
    kappa = kcoef * (1 + r**2) * (1 / chi + sp.Rational(48, 10) * nu + sp.Rational(1212, 100) * last)
    cg = (1 + r) * (1 - r + 2 * mu) * k_loc / (1 + r**2) * dnu_dy / nu
    return dict(rho=rho, eps=eps, P=P, beta=beta, kappa=kappa, k=k_loc,
                K_y=-kappa * sp.sqrt(k_loc) * (dk_dy - cg), K_cg=kappa * sp.sqrt(k_loc) * cg)


def stress(law: dict, grad) -> sp.Matrix:
    """The stress (7), tensile-positive, for the velocity gradient ``grad`` (3 x 3, grad[i, j] = du_i/dx_j).

    (7) prints the isotropic rate term as (2/3) rho k^(1/2) div u, which lacks a length (rho k^(1/2) div u
    is a stress over a length); with beta = beta_0 f1 (9) in its place the deviatoric stress
    beta k^(1/2) (grad u + grad u^T - (2/3) div u I) is traceless (zero bulk viscosity), the reading used
    here.  Steady, fully developed flow has div u = 0 and does not see the term."""
    div = grad.trace()
    sk = sp.sqrt(law["k"])
    return -(law["P"] + sp.Rational(2, 3) * law["beta"] * sk * div) * sp.eye(3) + law["beta"] * sk * (grad + grad.T)


@lru_cache(maxsize=None)
def reduce_laws(switched: bool = False) -> Reduction:
    """Substitute (24) and (26) into the stated laws (4)-(12) and identify F0..F3.

    ``switched=False`` (the default, what the report checks) reduces the laws as stated.
    ``switched=True`` writes the three computable printed forms of the bulk as selectors
    (``BULK_SWITCHES``, 0 = derived, 1 = printed), put into the laws they come from so that every
    function derived from them follows:

    * ``f0_mu``: the collisional pressure of (8) with 4 mu chi for 4 nu chi, which is what (34)
      prints for F0 = P/(rho k); N = nu w^2 F0 (30) and F2, F3 (36), (37), whose printed forms
      divide by F0, follow, i.e. eps and K are unchanged, N is the printed one;
    * ``f3_nu``: the last term of kappa's bracket (12) nu chi (as (37) prints) for nu^2 chi;
    * ``f3_rounded``: kappa's coefficient 0.1422/2 (F3's 0.1422 of (37)) for (5/6) 0.0853.

    The last two change kappa of (12) itself, so the concentration-gradient part of the flux
    (11), which carries the same kappa, follows them too.

    Steps, each done by SymPy:

    1. u = (u(y), 0, 0), k(y), nu(y), rho = rho_0 nu; div u = 0.
    2. Stress (7)-(10).  Equation (7) is tensile-positive, so the compressive normal
       stress is N = -tau_yy (= P) and the shear stress is S = +tau_xy; (25) prints
       N = tau_yy, S = -tau_xy, a compressive-positive convention (see the errata).
    3. Energy flux (11)-(12) and dissipation (4)-(5).
    4. Scalings (26): y = d eta, u = (dg)^1/2 u_hat, k = dg w^2.
    5. F0 = N/(nu w^2), F1 = S/(w du/deta), F2 = eps/(N w),
       F3 = -K/(N dw/deta) with the concentration-gradient term dropped (as §4 does).
    """
    s_dg = sp.sqrt(d * g)
    du_dy = s_dg * DU / d
    grad = sp.zeros(3, 3)          # grad u = du/dy e_x (x) e_y (div u = 0)
    grad[0, 1] = du_dy
    law = stated_laws(switched)
    rho, eps = law["rho"], law["eps"]
    tau = stress(law, grad)
    Ky, Ky_cg = law["K_y"], law["K_cg"]
    # scales (26)
    s_stress = rho0 * d * g
    s_flux = rho0 * (d * g) ** sp.Rational(3, 2)
    s_rate = s_flux / d

    def nd(e, s):
        return sp.simplify(sp.powsimp(sp.expand_power_base(e / s, force=True), force=True))

    N_hat = nd(-tau[1, 1], s_stress)
    S_hat = nd(tau[0, 1], s_stress)
    eps_hat = nd(rho * eps, s_rate)
    K_hat = nd(Ky, s_flux)
    K_cg = nd(Ky_cg, s_flux)
    production = nd(tau[1, 0] * du_dy, s_rate)
    body_x = nd(rho * g * sp.sin(alpha), rho0 * g)
    body_y = nd(rho * g * sp.cos(alpha), rho0 * g)

    F0 = sp.factor_terms(sp.simplify(N_hat / (nu * W**2)))
    F1 = sp.simplify(S_hat / (W * DU))
    F2 = sp.simplify(eps_hat / (N_hat * W))
    F3 = sp.simplify(-(K_hat - K_cg) / (N_hat * DW))
    for name, e in (("F0", F0), ("F1", F1), ("F2", F2), ("F3", F3)):
        if e.free_symbols & {W, DW, DU, DNU}:
            raise RuntimeError(f"{name} still depends on the fields: {e}")
    return Reduction(
        N_hat=N_hat, S_hat=S_hat, eps_hat=eps_hat, K_hat=K_hat, K_cg=K_cg,
        production=production, body_x=body_x, body_y=body_y,
        F0=F0, F1=F1, F2=F2, F3=F3, k3=sp.simplify(nu * F0 * F3),
    )


def momentum_equations():
    """The x and y momentum balances (2) for the fields (24), as (27)-(28) would read.

    Steady, fully developed: 0 = rho b_x + d tau_xy/dy and 0 = rho b_y + d tau_yy/dy
    with b = g (sin alpha, -cos alpha, 0).  With S = tau_xy and N = -tau_yy these are
    dS/deta = -nu sin(alpha) and dN/deta = -nu cos(alpha).  Returned as the right-hand
    sides (dN/deta, dS/deta).
    """
    red = reduce_laws()
    return -red.body_y, -red.body_x


def energy_equation():
    """The balance (3) reduced: dK/deta = S du/deta - eps (the paper's (29))."""
    red = reduce_laws()
    return red.production - red.eps_hat
