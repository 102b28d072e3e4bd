"""The equations of Cao, Ahmadi & Massoudi (1996) *as printed*, typed from the paper.

Nothing here is derived.  Each entry of :data:`PRINTED` is one printed equation (or a
printed statement of §§2-5 / Appendix B that the report checks): its equation number,
the LaTeX as printed (typographical slips kept), and a SymPy transcription in the same
symbols as :mod:`symbolic.constitutive` and :mod:`symbolic.wall`, so that
:mod:`symbolic.report` can compare it with the derived expression.

Conventions of the transcription
--------------------------------
* Plain symbols stand for the quantities the printed relation is *about*
  (``N``, ``S``, ``F0`` ... ``F3``, ``G1``, ``G2``, ``C_w``, ``v_x``); the report
  substitutes derived expressions into them.
* ``v_x`` is the printed non-dimensional slip velocity v-hat_x; by (42) it is the flow
  velocity at the wall, u-hat(0) (``wall.u_w`` in the derivation).
* Where a printed relation involves functions of eta or grid values, ``expr`` is a
  callable taking those as arguments (a *template*), documented per entry.
* Decimals are kept exactly as printed (0.1422 is 1422/10000, not 5/3 x 0.0853).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp

from .constitutive import nu, chi, r, mu, alpha, W as w, DW as dw, DU as du
from .wall import theta, s_hat, d_hat, r_w, mu_w, omega, tan_a, B_sym as B
from .wall import F0s as F0, F1s as F1

__all__ = ["PRINTED", "Printed", "get"]

# ---------------------------------------------------------------------------
# Extra symbols of the printed relations
# ---------------------------------------------------------------------------
F2, F3 = sp.symbols("F2 F3", positive=True)
F5 = sp.Symbol("F5", positive=True)                     # (59) prints F_5 (undefined)
N = sp.Symbol(r"\hat{N}", real=True)                    # non-dimensional N, S of (26)
S = sp.Symbol(r"\hat{S}", real=True)
K = sp.Symbol(r"\hat{K}", real=True)
eps_hat = sp.Symbol(r"\hat{\epsilon}", real=True)
K_eta = sp.Symbol(r"\hat{K}'", real=True)               # dK/deta in (29)
v_x = sp.Symbol(r"\hat{v}_x", positive=True)            # printed v-hat_x (= u-hat at the wall by (42))
G1, G2, C_w = sp.symbols("G1 G2 C_w", real=True)
tau_xy, tau_yy = sp.symbols("tau_xy tau_yy", real=True)
sigma, sigma_0, d_len, s_len = sp.symbols("sigma sigma_0 d s", positive=True)
rho, k, T = sp.symbols("rho k T", positive=True)        # dimensional rho, fluctuation energy k, T = 2k/3
eta, H_hat = sp.symbols("eta H_hat", real=True)
n_grid, j_idx = sp.symbols("n j", positive=True, integer=True)
h_jm, h_j, h_jp = (sp.Symbol(n_, positive=True) for n_ in ("h_{j-1}", "h_j", "h_{j+1}"))
A_jm, A_j, A_jp = (sp.Symbol(n_, positive=True) for n_ in ("A_{j-1}", "A_j", "A_{j+1}"))   # (F3 N) at j-1, j, j+1
Q_j = sp.Symbol("Q_j", real=True)                                  # N_j (F2 - nu F0/F1 (S/N)^2)_j
w1, w2, h1 = sp.symbols("w_1 w_2 h_1", positive=True)
nu_n, F0_n, F1_n = sp.symbols("nu_n F0_n F1_n", nonnegative=True)   # (61): values at node n
cos_a = sp.cos(alpha)
# (B5): dot products
gk, gt, Uk, Ut = sp.symbols("g_k g_t U_k U_t", real=True)            # g.k, g.t, U.k, U.t
c2 = sp.Symbol("c2", positive=True)                                  # c^2

_csc2 = 1 / sp.sin(theta) ** 2
_GBp = 2 * _csc2 * (1 - sp.cos(theta)) - sp.cos(theta)     # [2 cosec^2(1-cos) - cos], as printed
_GAp = _csc2 * (1 - sp.cos(theta)) + sp.cos(theta)         # [cosec^2(1-cos) + cos], as printed in (19)


@dataclass(frozen=True)
class Printed:
    """One printed equation.

    number : the paper's label, e.g. "(17)" or "(B15)".
    latex  : the LaTeX as printed (from the paper's text, slips kept).
    expr   : SymPy transcription (an Expr, a dict of Exprs, a Relational, or a callable
             template; see ``note``).
    note   : what ``expr`` means and which symbols stand for what.
    """

    number: str
    latex: str
    expr: Any
    note: str = ""


# ---------------------------------------------------------------------------
# §2 Governing equations
# ---------------------------------------------------------------------------
def _bulk_term_7():
    """Dimension bookkeeping of the bulk term of (7): (2/3) rho k^{1/2} du_k/dx_k."""
    from sympy.physics.units.systems.si import dimsys_SI
    from sympy.physics.units import Dimension
    mass, length, time = Dimension("mass"), Dimension("length"), Dimension("time")
    density = mass / length**3
    velocity = length / time
    rate = 1 / time
    printed = density * velocity * rate               # rho k^{1/2} du_k/dx_k
    stress = mass / (length * time**2)                 # P
    beta_term = density * length * velocity * rate      # beta_0 k^{1/2} du/dx, beta_0 = 0.0853 rho_0 d
    return dimsys_SI, printed, stress, beta_term


def _integral_51(nuf, x, H):
    s = sp.Dummy("s")
    return -sp.Integral(nuf(s) * cos_a, (s, x, H))


def _I3_printed(lam, t, l):
    """(20) read literally: every tangent pair printed t t + t t."""
    out = sp.MutableDenseNDimArray.zeros(3, 3, 3)
    s2 = sp.sin(theta) ** 2
    for i in range(3):
        for j in range(3):
            for kk in range(3):
                out[i, j, kk] = ((s2 - 2) * lam[i] * lam[j] * lam[kk] - sp.Rational(1, 2) * s2 * (
                    lam[i] * (t[j] * t[kk] + t[j] * t[kk]) + lam[j] * (t[kk] * t[i] + t[kk] * t[i])
                    + lam[kk] * (t[i] * t[j] + t[i] * t[j])))
    return out


_ENTRIES = [
    Printed("(7)", r"\tau_{ij} = - \left(P + \frac{2}{3} \rho k^{1/2} \frac{\partial u_k}{\partial x_k} \right) "
                   r"\delta_{ij} + \beta k^{1/2} \left(\frac{\partial u_i}{\partial x_j} + "
                   r"\frac{\partial u_j}{\partial x_i} \right)",
            _bulk_term_7,
            "callable -> (dimension system, dim of rho k^1/2 div u, dim of stress, dim of beta k^1/2 grad u)"),
    Printed("(8)", r"P = \frac{1}{3} \rho k [2(1 + 4v\chi) + (1+r)(1-r+2\mu)]",
            sp.Rational(1, 3) * (2 * (1 + 4 * nu * chi) + (1 + r) * (1 - r + 2 * mu)),
            "P/(rho k)"),
    # §4
    Printed("(25)", r"N = \tau_{yy}, \quad S = -\tau_{xy}",
            {"N": tau_yy, "S": -tau_xy}, "N and S in terms of the stress components (non-dimensional)"),
    Printed("(27)", r"d\hat{N}/d\eta = -v \cos \alpha", -nu * cos_a, "dN/deta"),
    Printed("(28)", r"d\hat{S}/d\eta = -v \sin \alpha", -nu * sp.sin(alpha), "dS/deta"),
    Printed("(29)", r"d\hat{K}/d\eta - \hat{S}d\hat{u}/d\eta + \hat{\epsilon} = 0",
            K_eta - S * du + eps_hat, "residual; K_eta = dK/deta, du = du/deta"),
    Printed("(30)", r"\hat{N} = vw^2F_0(v)", nu * w**2 * F0, "N"),
    Printed("(31)", r"\hat{S} = F_1(v)wd\hat{u}/d\eta", F1 * w * du, "S"),
    Printed("(32)", r"\hat{e} = \hat{N}wF_2(v)", N * w * F2, "epsilon-hat (printed with the symbol e-hat)"),
    Printed("(33)", r"\hat{K} = -F_3(v)\hat{N}dw/d\eta", -F3 * N * dw, "K"),
    Printed("(34)", r"F_0(v) = \frac{1}{3}[2(1 + 4\mu\chi) + (1 + r)(1 - r + 2\mu)]",
            sp.Rational(1, 3) * (2 * (1 + 4 * mu * chi) + (1 + r) * (1 - r + 2 * mu)), "F0(nu)"),
    Printed("(35)", r"F_1(v) = 0.0853f_1(v)",
            sp.Rational(853, 10000) * (1 / chi + sp.Rational(32, 10) * nu + sp.Rational(1218, 100) * nu**2 * chi),
            "F1(nu), with f_1 of (10) inserted"),
    Printed("(36)", r"F_2(v) = \alpha_0v\chi[1 - r^2 + 2\mu(1 + r)]/F_0(v)",
            sp.Rational(3908, 1000) * nu * chi * (1 - r**2 + 2 * mu * (1 + r)) / F0,
            "F2(nu); F0 left as the symbol F0"),
    Printed("(37)", r"F_3(v) = \frac{0.1422(1 + r^2)(\chi^{-1} + 4.8v + 12.12v\chi)}{vF_0(v)}",
            sp.Rational(1422, 10000) * (1 + r**2) * (1 / chi + sp.Rational(48, 10) * nu
                                                    + sp.Rational(1212, 100) * nu * chi) / (nu * F0),
            "F3(nu); F0 left as the symbol F0"),
    Printed("(38)", r"\frac{d\hat{u}}{d\eta} = \frac{vwF_0}{F_1} \frac{\hat{S}}{\hat{N}}",
            nu * w * F0 / F1 * S / N, "du/deta"),
    Printed("(39)", r"\frac{d}{d\eta} \left(\hat{N}F_3 \frac{dw}{d\eta} \right) - w\hat{N} "
                    r"\left[F_2 - \frac{vF_0}{F_1} \left(\frac{\hat{S}}{\hat{N}} \right)^2 \right] = 0",
            lambda Nf, F0f, F1f, F2f, F3f, nuf, Sf, wf, x: (
                sp.diff(Nf * F3f * sp.diff(wf, x), x) - wf * Nf * (F2f - nuf * F0f / F1f * (Sf / Nf) ** 2)),
            "template (N, F0, F1, F2, F3, nu, S, w as functions of x, x) -> residual"),
    # §4.1 wall
    Printed("(42)", r"\hat{u} = \hat{v}_x", v_x, "u-hat at the wall"),
    Printed("(43)", r"\hat{N} = \frac{2}{3}\omega v_w w_w^2", sp.Rational(2, 3) * omega * nu * w**2, "N at the wall"),
    Printed("(44)", r"\hat{S} = \omega v_w w_w \left(\hat{v}_x G_1 + \frac{d\hat{u}_w}{d\eta} G_2 \right)",
            omega * nu * w * (v_x * G1 + du * G2), "S at the wall"),
    Printed("(45)", r"G_1 = \frac{4}{3(3\pi)^{1/2}} [2\operatorname{cosec}^2\theta(1 - \cos\theta) - \cos\theta]",
            4 / (3 * sp.sqrt(3 * sp.pi)) * _GBp, "G1(theta)"),
    Printed("(46)", r"G_2 = \frac{2}{(3\pi)^{1/2}} \frac{\sigma_0}{\sigma} \left\{ \frac{1}{2} \left(1 + "
                    r"\frac{\sigma}{\sigma_0} B \right) \sin^2\theta - \frac{2}{3} [2\operatorname{cosec}^2\theta"
                    r"(1 - \cos\theta) - \cos\theta] \right\}",
            2 / sp.sqrt(3 * sp.pi) * sigma_0 / sigma * (
                sp.Rational(1, 2) * (1 + sigma / sigma_0 * B) * sp.sin(theta) ** 2 - sp.Rational(2, 3) * _GBp),
            "G2 in sigma, sigma_0, B, theta"),
    Printed("(47)", r"\hat{S}\hat{v}_x - \omega C_w v_w w_w^3 = 2F_3(v_w)w_w^2(dw/d\eta)_w",
            {"lhs": S * v_x - omega * C_w * nu * w**3, "rhs": 2 * F3 * w**2 * dw},
            "lhs = K_w as (14) gives it, rhs = what (47) sets it equal to"),
    Printed("(48)", r"C_w = \frac{8}{3(3\pi)^{1/2}}(1 - r_w + 2\mu_w)(1 - \cos\theta)\text{cosec}^2\theta",
            8 / (3 * sp.sqrt(3 * sp.pi)) * (1 - r_w + 2 * mu_w) * (1 - sp.cos(theta)) * _csc2, "C_w"),
    Printed("(49)", r"\hat{v}_x = \frac{2w_w}{3G_1} \left[1 - \frac{3v_w F_0(v_w)}{2F_1(v_w)} G_2 \right] "
                    r"\frac{\hat{S}}{\hat{N}}",
            2 * w / (3 * G1) * (1 - 3 * nu * F0 / (2 * F1) * G2) * S / N, "v_x (slip)"),
    Printed("(50)", r"\left(\frac{dw}{d\eta} \right)_w = \frac{1}{F_3(v_w)} \left[\left(\frac{\hat{S}}{\hat{N}} "
                    r"\right) \hat{v}_x - \frac{3}{2} C_w w_w \right]",
            1 / F3 * (S / N * v_x - sp.Rational(3, 2) * C_w * w), "dw/deta at the wall"),
    # §5
    Printed("(51)", r"vF_0(v)w^2 = - \int_{\eta}^{\hat{H}} v \cos \alpha d\eta",
            lambda nuf, x, H: _integral_51(nuf, x, H),
            "template (nu as a function, eta, H) -> the printed N(eta)"),
    Printed("(52)", r"\frac{\hat{S}}{\hat{N}} = \tan \alpha = \text{const.}", tan_a, "S/N"),
    Printed("(53)", r"\eta_j = \frac{1}{2}\hat{H} \left[1 - \cos \frac{(j-1)\pi}{n-1} \right]",
            sp.Rational(1, 2) * H_hat * (1 - sp.cos((j_idx - 1) * sp.pi / (n_grid - 1))), "eta_j"),
    Printed("(54)", r"\left(\frac{d\hat{u}}{d\eta}\right)^{(k+1)} = \left(\frac{v}{F_1} \frac{\hat{S}}{\hat{N}}"
                    r"\right)^{(k+1)} w^{(k+1)}",
            nu / F1 * S / N * w, "du/deta"),
    Printed("(56)", r"a = \frac{1}{h_{j-1}(h_{j-1} + h_j)} (F_{3j-1}\hat{N}_{j-1} + F_{3j}\hat{N}_j)^{(k)}",
            (A_jm + A_j) / (h_jm * (h_jm + h_j)), "a; A = F3 N at the nodes"),
    Printed("(57)", r"b = \frac{1}{h_{j-1}(h_{j-1} + h_j)} (F_{3j-1}\hat{N}_{j-1} + F_{3j}\hat{N}_j)^{(k)} + "
                    r"\frac{1}{h_j(h_j + h_{j+1})} (F_{3j}\hat{N}_j + F_{3j+1}\hat{N}_{j+1})^{(k)} + "
                    r"\left[\hat{N}_j \left(F_{2j} - \frac{v_j F_{0j}}{F_{1j}} \left(\frac{\hat{S}}{\hat{N}} "
                    r"\right)^2 \right) \right]^{(k)}",
            (A_jm + A_j) / (h_jm * (h_jm + h_j)) + (A_j + A_jp) / (h_j * (h_j + h_jp)) + Q_j,
            "b; Q_j = N_j (F2 - nu F0/F1 (S/N)^2)_j"),
    Printed("(58)", r"c = \frac{1}{h_j(h_j + h_{j+1})} (F_{3j}\hat{N}_j + F_{3j+1}\hat{N}_{j+1})^{(k)}",
            (A_j + A_jp) / (h_j * (h_j + h_jp)), "c"),
    Printed("(59)", r"\left[\frac{3C_w}{2F_5(v_1)} + \frac{1}{h_1} \right]^{(k)} w_1^{(k+1)} + \frac{1}{h_1} "
                    r"w_2^{(k+1)} = \left(\frac{\hat{v}_x}{F_5(v_1)} \right)^{(k)} \frac{\hat{S}}{\hat{N}}",
            (3 * C_w / (2 * F5) + 1 / h1) * w1 + w2 / h1 - v_x / F5 * S / N, "residual (lhs - rhs)"),
    Printed("(60)", r"w_n^{(k+1)} - w_{n-1}^{(k+1)} = 0", None, "one-sided dw/deta = 0 at the free surface"),
    Printed("(61)", r"(\hat{v}_x)^{(k+1)} = \left\{ \frac{2w_1}{3G_1} \left[1 - \frac{3v_n F_0(v_n)}{2F_1(v_n)} "
                    r"G_2 \right] \right\}^{(k+1)} \frac{\hat{S}}{\hat{N}}",
            2 * w1 / (3 * G1) * (1 - 3 * nu_n * F0_n / (2 * F1_n) * G2) * S / N,
            "v_x with nu, F0, F1 at node n (free surface)"),
    Printed("(62)", r"[v_j F(v_j) w_j^2]^{(k+1)} = -\frac{1}{2} \cos \alpha \sum_{i=j}^{n-1} "
                    r"[h_i (v_i + v_{i+1})]^{(k+1)}",
            lambda hs, nus, j0: -sp.Rational(1, 2) * cos_a * sum(hs[i] * (nus[i] + nus[i + 1])
                                                                 for i in range(j0, len(nus) - 1)),
            "template (h list, nu list, j0 zero-based) -> printed N_j"),
    Printed("(64)", r"v_j^{(k+1)} = (1 - \Theta_v)v_j^{(k)} + \Theta_v(v_j^{(k+1)})_c", None, "relaxation of nu"),
    Printed("(65)", r"\hat{v}_x^{(k+1)} = (1 - \Theta_v)\hat{v}_x^{(k)} + \Theta_v(\hat{v}_x^{(k+1)})_c", None,
            "relaxation of the slip velocity"),
    # §3 wall terms
    Printed("(13)", r"M = \lambda \cdot \tau", lambda lam, tau: (lam.T * tau).T, "template (lambda, tau) -> M"),
    Printed("(14)", r"M \cdot v - D = K \cdot \lambda", None, "v = V_b - u_w"),
    Printed("(15)", r"D = \frac{8}{3(3\pi)^{1/2}} (1 - r_w + 2\mu_w) \omega \rho k^{3/2} (1 - \cos \theta) "
                    r"\operatorname{cosec}^2 \theta",
            8 / (3 * sp.sqrt(3 * sp.pi)) * (1 - r_w + 2 * mu_w) * omega * rho * k ** sp.Rational(3, 2)
            * (1 - sp.cos(theta)) * _csc2, "D in k"),
    Printed("(16)", r"M_i = \frac{2}{3} \omega \rho k \left\{ \lambda_i + (2v_i / (3\pi k)^{1/2}) "
                    r"[2 \operatorname{cosec}^2 \theta (1 - \cos \theta) - \cos \theta] + \left(\frac{3}{\pi k} "
                    r"\right)^{1/2} \sigma_0 \frac{\partial u_k}{\partial x_j} \left[\left(1 + B \frac{\sigma}{\sigma_0}"
                    r" \right) I_{ijk} + \lambda_j I_{ik} \right] \right\}",
            {"prefactor": sp.Rational(2, 3) * omega * rho * k, "slip": 2 / sp.sqrt(3 * sp.pi * k) * _GBp,
             "shear": sp.sqrt(3 / (sp.pi * k)) * sigma_0, "B_length": sigma / sigma_0},
            "pieces of the braces: prefactor, coefficient of v_i, of du_k/dx_j [...], what multiplies B"),
    Printed("(17)", r"B = \pi(1 + 5/8v\chi)/12\sqrt{2}, \quad \sigma_0 = (\sigma + d)/2, \quad "
                    r"\theta = \arcsin\left(\frac{1 + \hat{d}}{1 + \hat{s}}\right)",
            {"sin_theta": (1 + d_hat) / (1 + s_hat), "sigma_0": (sigma + d_len) / 2,
             "B": {"inverse": sp.pi * (1 + 5 / (8 * nu * chi)) / (12 * sp.sqrt(2)),
                   "linear": sp.pi * (1 + sp.Rational(5, 8) * nu * chi) / (12 * sp.sqrt(2)),
                   "sqrt2_up": sp.pi * (1 + sp.Rational(5, 8) * nu * chi) * sp.sqrt(2) / 12}},
            "sin(theta); sigma_0; the three groupings of the printed B"),
    Printed("(18)", r"\hat{d} = d/\sigma, \quad \hat{s} = s/\sigma", {"d_hat": d_len / sigma, "s_hat": s_len / sigma}),
    Printed("(19)", r"I_{ij} = \frac{2}{3}\{2[\operatorname{cosec}^2\theta(1 - \cos\theta) + \cos\theta]"
                    r"\lambda_i\lambda_k + [2\operatorname{cosec}^2\theta(1 - \cos\theta) - \cos\theta]"
                    r"(t_it_k + t_it_k)\}",
            lambda lam, t, l: sp.Rational(2, 3) * (2 * _GAp * lam * lam.T + _GBp * (t * t.T + t * t.T)),
            "template (lambda, t, l) -> I, literal reading (t t + t t = 2 t t; l unused)"),
    Printed("(20)", r"I_{ijk} = (\sin^2\theta - 2)\lambda_i\lambda_j\lambda_k - \frac{1}{2}\sin^2\theta"
                    r"[\lambda_i(t_jt_k + t_jt_k) + \lambda_j(t_kt_i + t_kt_i) + \lambda_k(t_it_j + t_it_j)]",
            lambda lam, t, l: _I3_printed(lam, t, l),
            "template (lambda, t, l) -> I_ijk, literal reading (t t + t t = 2 t t; l unused)"),
    Printed("§3 condition", r"\hat{d} < -1 + (1 + 2\hat{s})^{1/2}",
            sp.Lt(d_hat, -1 + sp.sqrt(1 + 2 * s_hat)), "condition that no particle hits the flat wall"),
    # Appendix B
    Printed("(B5)", r"c'^2 \approx c^2 + 2(1 + r_w)(g \cdot k)[U \cdot (k + \mu_w t)] - (1 - r_w^2)(g \cdot k)^2 "
                    r"- 2\mu_w(1 + r_w)(g \cdot k)(g \cdot t)",
            c2 + 2 * (1 + r_w) * gk * (Uk + mu_w * Ut) - (1 - r_w**2) * gk**2 - 2 * mu_w * (1 + r_w) * gk * gt,
            "c'^2 in the dot products g.k, g.t, U.k, U.t"),
    Printed("(B6)", r"\mathbb{C}(\psi) = \frac{m\omega \operatorname{cosec}^2\theta}{\pi} \iint \Delta\psi "
                    r"f(c, r + \sigma_0 k)(g \cdot k) d\bar{k} dc",
            {"prefactor": sp.Symbol("m", positive=True) * omega / sp.sin(theta) ** 2 / sp.pi},
            "prefactor of the collision integral"),
    Printed("(B8)", r"M^r = \frac{m\omega \operatorname{cosec}^2\theta}{\pi} (1 + r_w) \iint k f(c, r + \sigma_0 k)"
                    r"(g \cdot k)^2 d\bar{k} dc",
            {"prefactor": sp.Symbol("m", positive=True) * omega / sp.sin(theta) ** 2 / sp.pi * (1 + r_w)},
            "coefficient of iint k f (g.k)^2"),
    Printed("(B12)", r"D^r = \frac{m\omega(1+r_w)\text{cosec}^2\theta}{2\pi} \iint (1-r_w)f(\mathbf{c}, \mathbf{r} + "
                     r"\sigma_0\mathbf{k})(\mathbf{g} \cdot \mathbf{k})^3 d\bar{\mathbf{k}}dc",
            {"prefactor": sp.Symbol("m", positive=True) * omega * (1 + r_w) / sp.sin(theta) ** 2 / (2 * sp.pi)
             * (1 - r_w)}, "coefficient of iint f (g.k)^3"),
    Printed("(B13)", r"D^f = \frac{m\omega(1+r_w)\text{cosec}^2\theta}{2\pi} \iint 2\mu_w f(\mathbf{c}, \mathbf{r} + "
                     r"\sigma_0\mathbf{k})(\mathbf{g} \cdot \mathbf{k})^2(\mathbf{g} \cdot \mathbf{t}) "
                     r"d\bar{\mathbf{k}}dc",
            {"prefactor": sp.Symbol("m", positive=True) * omega * (1 + r_w) / sp.sin(theta) ** 2 / (2 * sp.pi)
             * 2 * mu_w}, "coefficient of iint f (g.k)^2 (g.t)"),
    Printed("(B14)", r"f(\mathbf{c}, \mathbf{r}, t) = n(2\pi T)^{-3/2} [1 - (\sqrt{2}dB/\pi^{1/2}T^{3/2}"
                    r"\mathbf{C} \cdot \hat{\mathbf{D}} \cdot \mathbf{C}) \exp(-C^2/2T)]",
            None, "as transcribed: the Maxwellian factor sits inside the bracket"),
    Printed("(B15)", r"\mathbf{M}_i^r = \frac{1}{2}(1+r_w)\rho\omega T \left\{ \lambda_i + (2/\pi)^{1/2}"
                     r"(2v_i/3T^{1/2})[2\text{cosec}^2\theta(1 - \cos\theta) - \cos\theta] + (2/\pi)^{1/2} "
                     r"\left(\sigma_0 \frac{\partial u_k}{\partial x_j} \left[\left(1 + B \frac{d}{\sigma_0} \right) "
                     r"I_{ijk} + \lambda_j I_{ik} \right] \right) \right\}",
            {"prefactor": sp.Rational(1, 2) * (1 + r_w) * rho * omega * T,
             "slip": sp.sqrt(2 / sp.pi) * 2 / (3 * sp.sqrt(T)) * _GBp,
             "shear": sp.sqrt(2 / sp.pi) * sigma_0, "B_length": d_len / sigma_0},
            "pieces of the braces, as (16)"),
    Printed("(B16)", r"D^r = (2/\pi)^{1/2}(1-r_w)\rho\omega(1+r_w)T^{3/2}(1 - \cos\theta)\text{cosec}^2\theta",
            sp.sqrt(2 / sp.pi) * (1 - r_w) * rho * omega * (1 + r_w) * T ** sp.Rational(3, 2)
            * (1 - sp.cos(theta)) * _csc2, "D^r"),
    Printed("(B19)", r"\mathbf{M}^f = \frac{\mu_w\omega \text{cosec}^2\theta (1+r_w)mn}{\pi (2T)^{3/2}} \iint \ldots",
            {"normalisation": (2 * T) ** sp.Rational(3, 2)}, "the Maxwellian normalisation printed"),
    Printed("(B21)", r"D^f = \frac{\mu_w mn \omega (1 + r_w) \operatorname{cosec}^2 \theta}{\pi (2\pi T)^{3/2}} "
                     r"\iint \ldots", {"normalisation": (2 * sp.pi * T) ** sp.Rational(3, 2)}, ""),
    Printed("(B22)", r"D^f = (2/\pi)^{1/2} (\frac{1}{2} \pi \mu_w) \rho \omega (1 + r_w) T^{3/2} "
                     r"(1 - \cos \theta) \operatorname{cosec}^2 \theta",
            sp.sqrt(2 / sp.pi) * (sp.pi * mu_w / 2) * rho * omega * (1 + r_w) * T ** sp.Rational(3, 2)
            * (1 - sp.cos(theta)) * _csc2, "D^f"),
    Printed("(B24)", r"D = (2/\pi)^{1/2} (1 - r_w + \frac{1}{2} \pi \mu_w) \rho \omega (1 + r_w) T^{3/2} "
                     r"(1 - \cos \theta) \operatorname{cosec}^2 \theta",
            sp.sqrt(2 / sp.pi) * (1 - r_w + sp.pi * mu_w / 2) * rho * omega * (1 + r_w) * T ** sp.Rational(3, 2)
            * (1 - sp.cos(theta)) * _csc2, "D"),
]

#: number -> Printed
PRINTED = {e.number: e for e in _ENTRIES}

#: Printed sentences the report checks (quoted from the paper).
STATEMENTS = {
    "§4 neglect": "Note that in equation (2), the diffusion of energy due to the concentration gradient is neglected.",
    "§3 roughness": ("By increasing \\hat{d} or decreasing \\hat{s}, additional surface area of the wall becomes "
                     "available for collisions, and consequently the boundary becomes effectively more rough."),
    "§6 roughness": ("When \\hat{s} increases or \\hat{d} decreases, the boundary becomes more rough, and both the "
                     "mean and the slip velocities decrease."),
    "§6 conclusion xii": ("As s/sigma decreases or sigma/d increases, the mean velocity, the slip velocity and the "
                          "fluctuation kinetic energy decrease, while the solid volume fraction increases."),
    "§6 flux": ("Here for mu < 0.21, K is positive indicating that the production of energy near the wall exceeds "
                "the dissipation rate. Thus, fluctuation energy flows from the wall toward the free surface."),
    "§4.1 free surface": ("Equations (40) and (41) imply that the normal stress N and gradient of fluctuation "
                          "energy (dw/deta) are zero at the free surface."),
}

#: (H/d, mean nu) pairs stated in §6 for figures 4, 5, 9, 10 (for the later validation issue).
STATED_MEAN_NU = {"figure 4": (20, 0.641), "figure 5": (6, 0.547), "figure 9": (23, 0.107), "figure 10": (14, 0.444)}


def get(number: str) -> Printed:
    """The printed entry for an equation number such as "(34)"."""
    return PRINTED[number]
