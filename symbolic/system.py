"""The first-order boundary-value systems the solver integrates, and their Jacobians.

Two formulations of the same model (§4), each with four states:

``overburden`` (default)
    independent variable x = ln(N_0/N) in [0, X]; states (eta, u, phi, q).
    The exponential saltation layer becomes a finite x-interval on which every state
    varies slowly; the free surface N -> 0 is x -> infinity, truncated at X.
``height``
    independent variable eta = y/d in [0, L]; states (psi, u, phi, q), psi = ln N.

In both, ``phi = ln(nu/(nu_m - nu))`` maps (0, nu_m) onto the real line, ``q = K/N`` is
the energy flux per unit normal stress (bounded as N -> 0), and w follows explicitly
from (30): w^2 = N/(nu F0(nu)).  The derivative of nu with respect to phi is nu z
with z = 1 - nu/nu_m, which is how every phi-derivative below is formed.

The local relations used are all derived elsewhere: (27) and (30) differentiated give
G'(nu) w^2 nu' + 2 G w w' = -nu cos(alpha) with G = nu F0; the energy flux law (11)
gives K in terms of w' and nu'; together they are solved (linearly) for nu' and w'.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import constitutive as C
from . import wall as Wl
from . import walls as Wa
from .constitutive import nu, z, r, mu, chi, NU_M

# state, parameter and independent-variable symbols of the generated code
x, eta_s = sp.symbols("x eta")
eta, u, phi, q, psi = sp.symbols("eta u phi q psi", real=True)
tan_a, cos_a, N0 = sp.symbols("tan_a cos_a N0", positive=True)
# the bumpy wall's constants (its constant vector k, not the core parameters: symbolic/walls.py)
G1, C_w, g2a, g2b = Wa.G1, Wa.C_w, Wa.g2a, Wa.g2b
cg_flux = sp.Symbol("cg_flux", nonnegative=True)     # 1: keep the concentration-gradient flux of (11), 0: drop it
b0, b1, b2 = Wl.b0, Wl.b1, Wl.b2
# the switches between derived and computable printed forms (symbolic/readings.py, FORM_SWITCHES):
# the bulk ones of constitutive.py, then the sign of the wall energy flux (1 derived, -1 as (47), (50)
# print it) and the shear rate of the velocity (0: (38); 1: (54), which drops F0)
f0_mu, f3_nu, f3_rounded = C.BULK_SWITCHES
q_sign = Wa.q_sign
shear_54 = sp.Symbol("shear_54", nonnegative=True)
FORM_PARAMS = (f0_mu, f3_nu, f3_rounded, q_sign, shear_54)
#: the derived value of each form parameter
FORM_DERIVED = {f0_mu: 0, f3_nu: 0, f3_rounded: 0, q_sign: 1, shear_54: 0}

#: The one ordered tuple of state names per formulation.  Index 0 is the "other"
#: coordinate (eta, or psi = ln N); indices 1-3 have the same meaning in both.
STATE_NAMES = {
    "overburden": ("eta", "u", "phi", "q"),
    "height": ("psi", "u", "phi", "q"),
}
INDEPENDENT = {"overburden": "x", "height": "eta"}
#: Parameters of the generated system, in order: no wall constant (each wall has its own vector k,
#: symbolic/walls.py); q_sign is a reading's switch (the sign (50) prints), read by the walls that use it.
PARAMS = (tan_a, cos_a, N0, r, mu, cg_flux) + FORM_PARAMS
PARAM_NAMES = tuple(s.name for s in PARAMS)
#: the parameters the coefficient functions take besides (nu, z, r, mu)
BULK_PARAM_NAMES = tuple(s.name for s in C.BULK_SWITCHES)
#: Outputs of the coefficient function, in order: the functions of nu the generated system,
#: its Jacobian and the wall conditions are written in (:func:`build_factored`).
COEFFICIENT_NAMES = ("chi", "F0", "F1", "F2", "F3", "k3", "G", "dG_dnu",
                     "dF0_dnu", "dF1_dnu", "dF2_dnu", "dF3_dnu",
                     "dchi_dnu", "d2G_dnu2", "k_cg", "dk_cg_dnu")
#: the coefficients without derivatives (what the systems and the wall residuals need; their
#: Jacobians need the rest), evaluated alone where no Jacobian is wanted
VALUE_NAMES = ("chi", "F0", "F1", "F2", "F3", "k3", "G", "dG_dnu", "k_cg")

#: The two systems: without the concentration-gradient flux (the paper's §4) and with it.
FLUX_OPTIONS = (False, True)


chi1, chi2 = sp.symbols("chi1 chi2", real=True)   # d chi/d nu, d^2 chi/d nu^2 (opaque)


def d_dnu(e):
    """Total derivative in nu of an expression in (nu, z, chi, chi1), chi = chi(nu).

    z = 1 - nu/nu_m appears explicitly through d nu/d phi = nu z.
    chi, chi1 = chi'(nu) and chi2 = chi''(nu) stay opaque symbols, so one derivation
    serves every radial distribution; the generated code takes them from a closure
    module (:mod:`symbolic.closures`, ``closures.chi_derivatives``).
    """
    return (sp.diff(e, nu) - sp.diff(e, z) / NU_M
            + sp.diff(e, chi) * chi1 + sp.diff(e, chi1) * chi2)


def d_dphi(e):
    """Derivative in phi = ln(nu/(nu_m - nu)): d nu/d phi = nu z, z = 1 - nu/nu_m."""
    return nu * z * d_dnu(e)


@dataclass(frozen=True)
class System:
    """The symbolic model for one flux option: coefficients, both systems, boundary conditions.

    chi, chi' and chi'' are the opaque symbols ``chi``, ``chi1``, ``chi2``: one System
    serves every closure.
    """

    cg_flux: bool
    coefficients: tuple          # expressions in (nu, z, chi, chi1, r, mu), order COEFFICIENT_NAMES
    local: dict                  # nu', w', u', q', psi' (per eta) in (nu, z, w, N, q, ...)
    rhs: dict                    # formulation -> tuple of 4 expressions
    jac: dict                    # formulation -> 4x4 Matrix (d rhs / d state)
    bc: dict                     # formulation -> (residuals tuple, dbc/dya Matrix, dbc/dyb Matrix)
    slip: sp.Expr                # u_w(nu, w) at the wall (derived (49))
    wall_flux: sp.Expr           # K_w/N_w (derived (50))


def _derive(G, Gp, F0, F1, F2, K_law, d_phi, B_nu, tidy=lambda e: e, switched=False):
    """The local relations, both systems, their Jacobians and the boundary conditions, from
    the functions of nu they are written in.

    With ``switched`` the velocity rate and the wall energy flux carry the form parameters
    ``shear_54`` and ``q_sign`` (their derived values 0 and 1 give the derived system):

    * du/deta = S/(F1 w f), f = 1 - shear_54 + shear_54 F0: (38) for 0, (54) as printed for 1
      (F0 dropped).  Only the velocity follows (54), as in §5's step (v); the production
      S du/deta of the energy balance keeps (38), as (39) and (57) print it, and so does the
      slip (49);
    * q(0) = q_sign (tan(alpha) u_w - (3/2) C_w w): 1 as derived from (14), -1 the sign of (50)
      as printed.

    G = nu F0 (30), Gp = dG/dnu, F0, F1, F2 (34)-(36), the energy-flux law ``K_law`` (11) in
    (w, w_p = w', nu_p = nu', nu) and ``B_nu`` (17) are either the derived expressions
    (:func:`build_system`) or opaque symbols (:func:`build_factored`); ``d_phi`` is the
    matching derivative in phi.  The law must equal the energy flux q N.
    ``tidy`` rewrites each local rate before the systems are formed from it (the factored
    rates are short enough to factor; the written-out ones are left as they come).
    """
    w = sp.Symbol("w", positive=True)
    N = sp.Symbol("N", positive=True)
    nup, wp = sp.symbols("nu_p w_p")
    # local balance: solve (27)+(30) and (11) for nu' and w' given K = q N; both relations
    # are linear in (nu', w'); solve by Cramer's rule, keeping the factored coefficients
    # (sp.solve would expand them into long polynomials)
    rows = [Gp * w**2 * nup + 2 * G * w * wp + nu * cos_a, K_law - q * N]
    A, rhs_vec = sp.linear_eq_to_matrix([sp.expand(e, mul=False, power_base=False) for e in rows],
                                        [nup, wp])
    A = A.applyfunc(sp.factor_terms)
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    nu_eta = ((rhs_vec[0] * A[1, 1] - A[0, 1] * rhs_vec[1]) / det).subs(N, G * w**2)
    w_eta = ((A[0, 0] * rhs_vec[1] - rhs_vec[0] * A[1, 0]) / det).subs(N, G * w**2)
    for e in rows:
        chk = sp.simplify(e.subs({nup: nu_eta, wp: w_eta, N: G * w**2}))
        if chk != 0:
            raise RuntimeError(f"local solve failed: residual {chk}")
    S = tan_a * N
    shear = 1 - shear_54 + shear_54 * F0 if switched else 1
    u_eta = (S / (F1 * w * shear)).subs(N, G * w**2)        # (31), S = tan(alpha) N; (54) if shear_54
    prod = (S * S / (F1 * w)).subs(N, G * w**2)             # S du/deta
    eps = (N * w * F2).subs(N, G * w**2)                    # (32)
    psi_eta = -nu * cos_a / (G * w**2)                      # (27) / N
    q_eta = (prod - eps) / (G * w**2) - q * psi_eta
    phi_eta = nu_eta / (nu * z)
    local = {k: tidy(v) for k, v in dict(nu_eta=nu_eta, w_eta=w_eta, u_eta=u_eta, q_eta=q_eta, psi_eta=psi_eta,
                                         phi_eta=phi_eta, production=prod, dissipation=eps).items()}
    nu_eta, w_eta, u_eta, q_eta, psi_eta, phi_eta, prod, eps = local.values()

    # systems: substitute w from (30)
    w_height = sp.sqrt(sp.exp(psi) / G)
    w_over = sp.sqrt(N0 * sp.exp(-x) / G)
    rhs_h = tuple(e.subs(w, w_height) for e in (psi_eta, u_eta, phi_eta, q_eta))
    deta_dx = -1 / psi_eta
    rhs_o = tuple((e * deta_dx).subs(w, w_over) for e in (sp.Integer(1), u_eta, phi_eta, q_eta))
    states = {"overburden": (eta, u, phi, q), "height": (psi, u, phi, q)}
    rhs = {"overburden": rhs_o, "height": rhs_h}
    jac = {}
    for form, exprs in rhs.items():
        J = sp.zeros(4, 4)
        for i, e in enumerate(exprs):
            for j, s in enumerate(states[form]):
                J[i, j] = d_phi(e) if s is phi else sp.diff(e, s)
        jac[form] = J

    # wall: the bumpy wall's slip (49) and energy flux (50) as derived (symbolic/walls.py); the other
    # walls' conditions go through the same wall_bcs (build_wall)
    cond = Wa.WALLS[Wa.DEFAULT_WALL].conditions(dict(G=G, F1=F1, F0=F0, chi=chi))
    slip = cond.slip.subs(Wa.w, w)
    wall_flux = (cond.flux if switched else cond.flux.subs(q_sign, 1)).subs({Wa.w: w, Wa.U_W: Wl.u_w})
    bcs = wall_bcs(slip, wall_flux.subs(Wl.u_w, Wa.U_W), w, G, d_phi)
    return dict(local=local, rhs=rhs, jac=jac, bc=bcs, slip=slip, wall_flux=wall_flux)


def wall_bcs(slip, flux, w, G, d_phi):
    """The boundary conditions of both formulations for a wall's slip u_w(nu, w) and energy flux
    K_w/N_w(u, w, nu) (``flux`` in :data:`symbolic.walls.U_W`), with (41) at the top: per formulation
    (residuals, d/d ya, d/d yb, ya symbols, yb symbols).  w at the wall is (N_w/G(nu_a))^(1/2) (30)."""
    w_height = sp.sqrt(sp.exp(psi) / G)
    w_over = sp.sqrt(N0 * sp.exp(-x) / G)
    states = {"overburden": (eta, u, phi, q), "height": (psi, u, phi, q)}
    bcs = {}
    for form in ("overburden", "height"):
        st = states[form]
        ya = sp.symbols(" ".join(f"{n}_a" for n in STATE_NAMES[form]), real=True)
        yb = sp.symbols(" ".join(f"{n}_b" for n in STATE_NAMES[form]), real=True)
        sa = dict(zip(st, ya))
        w_a = (w_over.subs(x, 0) if form == "overburden" else w_height).subs(sa)
        slip_a = slip.subs(w, w_a).subs(phi, ya[2])
        flux_a = flux.subs({Wa.U_W: ya[1], w: w_a})
        first = ya[0] if form == "overburden" else ya[0] - sp.log(N0)
        res = (first, ya[1] - slip_a, ya[3] - flux_a, yb[3])
        Ja = sp.zeros(4, 4)
        Jb = sp.zeros(4, 4)
        for i, e in enumerate(res):
            for j in range(4):
                # the wall node's nu, z, chi belong to phi_a (d_phi); phi_b enters, if at
                # all, explicitly
                Ja[i, j] = d_phi(e) + sp.diff(e, ya[2]) if j == 2 else sp.diff(e, ya[j])
                Jb[i, j] = sp.diff(e, yb[j])
        bcs[form] = (res, Ja, Jb, ya, yb)
    return bcs


@dataclass(frozen=True)
class WallSystem:
    """One registered wall written in the opaque coefficients (COEFFICIENT_SYMBOLS): its slip u_w and
    flux K_w/N_w (in ``symbolic.walls.U_W`` and w), the flux's parts (value at w = 0 and slope in w:
    every wall's flux is linear in w at given u_w), and the boundary conditions of both formulations."""

    name: str
    constants: tuple             # the constant symbols, in the order of k
    slip: sp.Expr
    flux: sp.Expr
    flux_parts: tuple
    bc: dict
    conditions: object           # symbolic.walls.Conditions


@lru_cache(maxsize=None)
def build_wall(name: str) -> WallSystem:
    """The wall ``name`` of symbolic/walls.py in the factored model's coefficients."""
    c = COEFFICIENT_SYMBOLS
    wall = Wa.WALLS[name]
    cond = wall.conditions(dict(G=c["G"], F1=c["F1"], F0=c["F0"], chi=c["chi"]))
    w = Wa.w
    if sp.diff(cond.flux, w, 2) != 0:
        raise RuntimeError(f"the {name} wall's energy flux is not linear in w: {cond.flux}")
    parts = (sp.factor(cond.flux.subs(w, 0)), sp.factor(sp.diff(cond.flux, w)))
    bcs = wall_bcs(cond.slip, cond.flux, w, c["G"], factored_d_phi)
    return WallSystem(name=name, constants=tuple(wall.constants()), slip=cond.slip, flux=cond.flux, flux_parts=parts,
                      bc=bcs, conditions=cond)


@lru_cache(maxsize=None)
def build_system(cg_flux: bool = False, switched: bool = False) -> System:
    """Derive the system for one flux option (the paper's §4 drops the flux: ``cg_flux=False``),
    written out in (nu, z, chi, chi', chi'').  ``switched`` writes the form parameters
    (``FORM_PARAMS``) into it, as the generated system has them; without, the derived laws."""
    red = C.reduce_laws(switched)
    F0, F1, F2, F3, k3 = red.F0, red.F1, red.F2, red.F3, red.k3
    G = nu * F0
    Gp = d_dnu(G)
    coeffs = (chi, F0, F1, F2, F3, k3, G, Gp, d_dnu(F0), d_dnu(F1), d_dnu(F2), d_dnu(F3))
    w = sp.Symbol("w", positive=True)
    nup, wp = sp.symbols("nu_p w_p")
    K_law = red.K_hat if cg_flux else red.K_hat - red.K_cg
    K_law = K_law.subs({C.W: w, C.DW: wp, C.DNU: nup})
    d = _derive(G, Gp, F0, F1, F2, K_law, d_dphi, Wl.B_of_nu(), switched=switched)
    return System(cg_flux=cg_flux, coefficients=coeffs, **d)


#: the coefficients as opaque symbols, by name (the generated code's names)
_POSITIVE = ("F0", "F1", "F3", "k3", "G", "dG_dnu")       # positive on (0, nu_m); F2, k_cg >= 0 for r <= 1
COEFFICIENT_SYMBOLS = {n: (chi if n == "chi" else sp.Symbol(n, positive=True) if n in _POSITIVE
                           else sp.Symbol(n, real=True)) for n in COEFFICIENT_NAMES}


def factored_d_phi(e):
    """d/d phi of an expression written in the opaque coefficients (COEFFICIENT_SYMBOLS): the chain
    rule through nu, z = 1 - nu/nu_m and each coefficient's nu-derivative symbol (d nu/d phi = nu z).
    Refuses a coefficient whose nu-derivative is not among the symbols."""
    return nu * z * factored_d_nu(e)


def factored_d_nu(e):
    """d/d nu of an expression written in the opaque coefficients (COEFFICIENT_SYMBOLS), as
    :func:`factored_d_phi` without its factor nu z."""
    c = COEFFICIENT_SYMBOLS
    deriv = {c["chi"]: c["dchi_dnu"], c["G"]: c["dG_dnu"], c["dG_dnu"]: c["d2G_dnu2"],
             c["F0"]: c["dF0_dnu"], c["F1"]: c["dF1_dnu"], c["F2"]: c["dF2_dnu"], c["F3"]: c["dF3_dnu"],
             c["k3"]: c["dG_dnu"] * c["F3"] + c["G"] * c["dF3_dnu"], c["k_cg"]: c["dk_cg_dnu"]}
    opaque = e.free_symbols & set(c.values())
    if not opaque <= set(deriv):
        raise RuntimeError(f"no nu-derivative for {sorted(map(str, opaque - set(deriv)))}")
    return sp.diff(e, nu) - sp.diff(e, z) / NU_M + sum((sp.diff(e, s) * deriv[s] for s in opaque), sp.S.Zero)


@dataclass(frozen=True)
class Factored:
    """The model written in the coefficients (COEFFICIENT_NAMES) as opaque functions of nu.

    ``definitions`` gives each coefficient as derived (in nu, z, chi, chi', chi'', r, mu);
    ``local``, ``rhs``, ``jac``, ``bc``, ``slip``, ``wall_flux`` are those of :class:`System`
    with G, dG/dnu, F1, F2, k3, k_cg, chi (and, in the Jacobians, their nu-derivatives) left
    as symbols, and the flux option as the parameter ``cg_flux`` (0 or 1) multiplying the
    concentration-gradient term: one system serves both options, and each coefficient is
    evaluated once per node.  Substituting ``definitions`` gives ``build_system(switched=True)`` again.
    """

    definitions: dict            # name -> expression, order COEFFICIENT_NAMES
    local: dict
    rhs: dict
    jac: dict
    bc: dict
    slip: sp.Expr
    wall_flux: sp.Expr


@lru_cache(maxsize=None)
def build_factored() -> Factored:
    """Derive the model in terms of the coefficient functions (both flux options at once), with the
    form parameters (``FORM_PARAMS``) of every switch between a derived and a printed form."""
    red = C.reduce_laws(switched=True)
    c = COEFFICIENT_SYMBOLS
    F0, F1, F2, F3 = red.F0, red.F1, red.F2, red.F3
    G = nu * F0
    W, DW, DNU = C.W, C.DW, C.DNU
    k_cg = sp.factor(red.K_cg / (W**3 * DNU))
    if not {W, DW, DNU}.isdisjoint(k_cg.free_symbols):
        raise RuntimeError(f"the concentration-gradient flux is not k_cg(nu) w^3 nu': k_cg = {k_cg}")
    # (11) as K = -k3 w^2 w' + k_cg w^3 nu', with k3 = nu F0 F3 (38): check, then use symbols
    for e in (red.k3 - G * F3, red.K_hat - red.K_cg + red.k3 * W**2 * DW):
        if sp.simplify(e) != 0:
            raise RuntimeError(f"the energy-flux law (11) is not of the assumed form: residual {sp.simplify(e)}")
    definitions = dict(zip(COEFFICIENT_NAMES, (
        chi, F0, F1, F2, F3, red.k3, G, d_dnu(G), d_dnu(F0), d_dnu(F1), d_dnu(F2), d_dnu(F3),
        chi1, d_dnu(d_dnu(G)), k_cg, d_dnu(k_cg))))
    w = sp.Symbol("w", positive=True)
    nup, wp = sp.symbols("nu_p w_p")
    K_law = -c["k3"] * w**2 * wp + cg_flux * c["k_cg"] * w**3 * nup
    B_nu = Wl.B_of_nu()
    d = _derive(c["G"], c["dG_dnu"], c["F0"], c["F1"], c["F2"], K_law, factored_d_phi, B_nu, tidy=sp.factor,
                switched=True)
    return Factored(definitions=definitions, **d)


@lru_cache(maxsize=None)
def wall_constants():
    """G1, C_w, g2a, g2b as functions of the wall inputs (derived sin(theta)).

    Inputs: s_hat, d_hat, r_w, mu_w, f_w (friction factor), and the 0/1 selectors
    ``prefactor_d`` (1: sigma_0/d, derived; 0: sigma_0/sigma, printed (46)) and
    ``length_d`` (1: d/sigma_0 as in (B15); 0: sigma/sigma_0 as in (16), (46)).
    """
    Wd = Wl.derive_wall()
    g2a_e, g2b_e = Wl.G2_split()
    pref_d, len_d = sp.symbols("prefactor_d length_d", nonnegative=True)
    L0e = pref_d * Wl.G2_PREFACTORS["sigma0_over_d"] + (1 - pref_d) * Wl.G2_PREFACTORS["sigma0_over_sigma"]
    elle = len_d * Wl.B_LENGTHS["d"] + (1 - len_d) * Wl.B_LENGTHS["sigma"]
    st = Wl.sin_theta_derived()
    ct = sp.sqrt(1 - st**2)
    th_sub = {sp.sin(Wl.theta): st, sp.cos(Wl.theta): ct}

    def geo(e):
        e = sp.expand_trig(e)
        return e.subs(th_sub).subs({Wl.L0: L0e, Wl.ell: elle})

    inputs = (Wl.s_hat, Wl.d_hat, Wl.r_w, Wl.mu_w, Wl.fw, pref_d, len_d)
    outputs = (st, geo(Wd.G1), geo(Wd.C_w), geo(g2a_e), geo(g2b_e))
    return inputs, outputs
