"""The iterative finite-difference scheme of §5 of the paper, as an independent cross-check.

Steps, as in §5 (derived forms; the printed forms can be switched on, see ``PRINTABLE``):

* grid (53): eta_j = (H/2)[1 - cos((j-1) pi/(n-1))], j = 1..n, h_j = eta_{j+1} - eta_j;
* (ii) w from the tridiagonal system (55)-(58), wall row (59), surface row (60), with the
  coefficients from iteration k and solved with ``scipy.linalg.solve_banded``.  The
  conduction coefficient F3 N is evaluated as k3 w^2 (k3 = nu F0 F3, finite at nu = 0);
  conservative form a = (k_{j-1}+k_j)/(h_{j-1}(h_{j-1}+h_j)),
  c = (k_j+k_{j+1})/(h_j(h_{j-1}+h_j)), b = a + c + N_j[F2 - nu F0 tan^2(alpha)/F1];
  wall row [3 C_w/(2 F3) + 1/h1] w1 - w2/h1 = u_w tan(alpha)/F3 (energy flux into the
  flow at the wall, (50) as derived; its terms in C_w and u_w change sign with the scene's
  ``wall_energy_sign = "printed"``); surface row w_n = w_{n-1};
* (iii) nu from (62) by Newton-Raphson (vectorised over the nodes: (62) is triangular,
  its differenced form is bidiagonal, and Newton on it is Newton on (62));
* (iv) slip (61) as derived (49): u_w = (2 w1/(3 G1))[1 - 3 nu1 F0 G2/(2 F1)] tan(alpha);
* (v) u from (54) as derived from (38), du/deta = nu w F0 tan(alpha)/F1 (as printed, F0 dropped, with
  the scene's ``shear_rate = "eq54"`` or ``printed={"54"}``), by classical RK4
  over each grid interval.  The right-hand side depends on eta only and is known at the
  nodes, so the RK4 midpoint values come from a not-a-knot cubic spline of the integrand
  through the nodes; RK4 is then Simpson's rule with spline midpoints, O(h^4) for a
  smooth integrand, so u is limited by the O(h^2) accuracy of nu and w, not by RK4;
* under-relaxation (63)-(65) with Theta_w, Theta_v (Theta_v also for the slip, (65));
* stop when every variable (u, nu, w, u_w) changed by less than ``tol`` (1e-4 in the
  paper) of its absolute value between two iterations.

Closure of (62) (the holdup).  As printed, (62) integrates (51) down from the free surface
with nu_n = 0 (``closure="surface"``).  That discrete equation has nu_{n-1} = 0 as its only
root unless w_{n-1}^2 < cos(alpha) h_{n-1}/(2 F0(nu_{n-1})) (a surface temperature of
order 1/n), and with nu_{n-1} = 0 the same argument gives nu_{n-2} = 0 and so on: the
scheme collapses to nu = 0 (no material), mirroring the continuum result that nu = 0 at
a finite height forces the trivial state.  ``closure="holdup"`` (the default) instead
treats N(0) = m cos(alpha) as given, m being the scene's holdup:
N_j = cos(alpha)[m - trapezoid_{0..eta_j} nu], which is (51) integrated from the wall;
nu_n is then not forced to 0, and H is chosen (``height=None``) so large that the
normal stress left at the top, N_n/N0, is below ``tail_tol``, i.e. the free-surface
conditions (40), (41) hold to that accuracy and the holdup above H is below tail_tol m.

What it converges to (validation/results/paper_scheme_report.md): with the holdup fixed,
to the dilute steady states of figures 9 and 10, within 0.5e-4..2.7e-4 of collocation at
n = 150.  Which states it can reach at all is the spectral radius of one sweep's Jacobian at
each census state (:mod:`bvp_chute.studies.scheme_stability`, validation/results/
scheme_stability.md: 15 census states of figures 9, 10, 17, 18 and 19 under the readings
derived, printed_wall and paper_fit; ``printed`` has none there).  The dense steady states
(max nu 0.41-0.64) are unstable fixed points: the leading eigenvalue of the unrelaxed sweep
is real, +1.035 to +2.12, and the relaxed radius stays above 1 for every Theta in (0, 1]
(Theta_w = Theta_v, and every pair of a 6 x 6 grid), its slope at Theta -> 0 being positive,
so no under-relaxation reaches them: started on them the scheme runs away (w grows, the
material leaves [0, H]), and at small Theta the 1e-4 stopping rule can fire while it
diverges, so check ``PaperResult.residual`` and the history, not only the status.  The
dilute states of figures 9 and 10 are unstable without relaxation too, the other way: the
eigenvalue is real and below -1 (-1.02 and -1.33 under ``derived``), the unrelaxed iteration
alternates and grows, and Theta below 0.92-0.995 reaches them (rho 0.42-0.44 at the default
Theta = 0.7).  The relaxed radius is that of the sequential sweep, not
1 - Theta + Theta lambda ((iii) uses the relaxed w of the same sweep, (iv) the relaxed nu).

Discretisation order: every piece is second order in the local spacing (central
differences on the smooth map (53), trapezoid rule, one-sided wall and surface rows whose
spacing h_1 = h_{n-1} = O(n^-2)), so the error of the scheme is O(n^-2).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..model import NU_M, Scene, nu_z_from_phi, phi_from_nu
from ..solve.problem import Problem
from ..spec import Choice, Integer, Interval, check_fields

#: equations whose printed form can be run, -> what the printed form does
PRINTABLE = {
    "51": "(51)/(62) with the printed minus sign: nu F w^2 = -(cos a/2) sum h (nu+nu); "
          "only with closure='surface' (no positive root: the scheme collapses)",
    "54": "(54) as printed: du/deta = nu w tan(a)/F1 (F0 dropped)",
    "57": "(57)/(58) as printed: c and b use 1/(h_j (h_j + h_{j+1})) instead of 1/(h_j (h_{j-1} + h_j))",
    "59": "(59) as printed: + w2/h1 on the left (sign of the wall flux reversed in w2)",
    "61": "(61) as printed: nu F0 G2/F1 of the slip at the surface node n instead of the wall node 1",
}
#: printed forms that cannot be run: (62)'s F (read as F0), (59)'s F5 (read as F3)
NOT_RUNNABLE = {
    "62F": "(62) names F for F0; F is undefined, F0 is used",
    "59F5": "(59) names F5; there is no F5, F3 is used",
}
CLOSURES = ("holdup", "surface")
#: What each option of PaperOptions allows.
FIELDS = {
    "n": Integer(5),
    "closure": Choice(CLOSURES),
    "theta_w": Interval(0.0, 1.0, hi_closed=True),
    "theta_v": Interval(0.0, 1.0, hi_closed=True),
    "tol": Interval(0.0, None),
    "max_iter": Integer(1),
    "tail_tol": Interval(0.0, 1.0),
    "newton_tol": Interval(0.0, 1.0),
}
HEIGHT = Interval(0.0, None, note="or None: chosen by the tail criterion")
STATUSES = ("converged", "collapsed", "runaway", "not_converged", "failed")
EXPECTED_ORDER = 2.0


@dataclass(frozen=True)
class PaperOptions:
    """Options of the §5 scheme.

    Attributes
    ----------
    n : int
        Grid points of (53) (paper: 150).
    closure : {"holdup", "surface"}
        How (62) is closed: N(0) = m cos(alpha) fixed (default), or nu_n = 0 as printed.
    theta_w, theta_v : float
        Relaxation coefficients of (63)-(65), in (0, 1].  The paper does not give values.
    tol : float
        Stopping rule: relative change below tol everywhere (paper: 1e-4).
    max_iter : int
    height : float or None
        H/d of the grid; None: chosen so that N_n/N0 <= tail_tol (a few restarts).
    tail_tol : float
    printed : frozenset
        Keys of ``PRINTABLE`` to run as printed; empty = the derived scheme.
    newton_tol : float
        Newton on (62) stops at max |residual|/N0 below this.
    """

    n: int = 150
    closure: str = "holdup"
    theta_w: float = 0.7
    theta_v: float = 0.7
    tol: float = 1e-4
    max_iter: int = 3000
    height: float | None = None
    tail_tol: float = 1e-9
    printed: frozenset = frozenset()
    newton_tol: float = 1e-11

    def __post_init__(self):
        if self.height is not None:
            object.__setattr__(self, "height", HEIGHT.check("height", self.height))
        check_fields(self, FIELDS)
        pr = frozenset(self.printed)
        bad = pr - set(PRINTABLE)
        if bad:
            raise ValueError(f"printed = {sorted(bad)!r} is not valid; allowed: subsets of {sorted(PRINTABLE)}")
        if "51" in pr and self.closure != "surface":
            raise ValueError("printed '51' (the sign of (51)/(62)) only applies with closure='surface'")
        object.__setattr__(self, "printed", pr)


@dataclass(frozen=True)
class PaperResult:
    """Outcome of the §5 scheme.

    Attributes
    ----------
    status : str
        "converged" (stopping rule met with a flowing state), "collapsed" (closure
        "surface": the holdup fell below 1e-6 of the scene's, the trivial state nu = 0),
        "runaway" (closure "holdup": w grew without bound and the material left [0, H],
        holdup on the grid below 1e-6 m), "not_converged" (max_iter reached)
        or "failed" (the iteration left the valid range; see ``message``).
    eta, u, nu, w, N : ndarray
        Profiles at the grid nodes, wall first.
    history : dict of ndarray
        Per iteration: holdup (trapezoid of nu over [0, H]), tail_mass (N_n/cos(alpha), the
        material the normal stress at the top still carries: holdup + tail_mass = m in
        the holdup closure), residual (largest scaled residual of the
        discrete equations (55)-(62) at the new iterate), change (largest relative change,
        the quantity of the stopping rule), slip.
    """

    status: str
    success: bool
    message: str
    options: PaperOptions
    iterations: int
    height: float
    eta: np.ndarray
    u: np.ndarray
    nu: np.ndarray
    w: np.ndarray
    N: np.ndarray
    slip_velocity: float
    surface_velocity: float
    flow_rate: float
    wall_nu: float
    wall_w: float
    holdup: float
    holdup_target: float
    tail_ratio: float
    residual: float
    history: dict
    restarts: tuple
    wall_time_s: float
    scene: object = field(default=None, repr=False)

    def __call__(self, eta):
        """u, nu, w at heights ``eta`` (cubic interpolation through the nodes; flat above H)."""
        from scipy.interpolate import CubicSpline     # SciPy where used: a census imports none of it
        e = np.clip(np.asarray(eta, dtype=float), self.eta[0], self.eta[-1])
        return {k: CubicSpline(self.eta, getattr(self, k))(e) for k in ("u", "nu", "w", "N")}

    def comparable(self) -> dict:
        """The scalars the collocation ``Solution`` also reports (same names and meanings)."""
        return dict(slip_velocity=self.slip_velocity, surface_velocity=self.surface_velocity,
                    flow_rate=self.flow_rate, wall_nu=self.wall_nu, wall_w=self.wall_w,
                    holdup=self.holdup, max_nu=float(np.max(self.nu)))

    def summary(self) -> dict:
        d = dict(status=self.status, success=self.success, message=self.message,
                 iterations=self.iterations, height=self.height, n=self.options.n,
                 closure=self.options.closure, printed=sorted(self.options.printed),
                 holdup_target=self.holdup_target, tail_ratio=self.tail_ratio,
                 residual=self.residual, restarts=list(self.restarts), wall_time_s=self.wall_time_s)
        d.update(self.comparable())
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


# ---------------------------------------------------------------------------------------
def cosine_grid(H: float, n: int) -> np.ndarray:
    """(53): eta_j = (H/2)[1 - cos((j-1) pi/(n-1))], j = 1..n."""
    return 0.5 * H * (1.0 - np.cos(np.arange(n) * math.pi / (n - 1)))


class Model:
    """Coefficient evaluations of one Problem for the scheme (nu may be 0).

    Parameters
    ----------
    P : Problem
        The scene at its holdup; ``coef(nu)`` gives its coefficients (F0..F3, G, k3, ...) and
        ``slip(nu1, w1)`` the slip (49)/(61).
    """

    def __init__(self, P: Problem):
        self.P = P
        self.r, self.mu = P.scene.r, P.scene.mu

    def coef(self, nu):
        return self.P.coefficients_nu(nu)

    def slip(self, nu1, w1):
        """(49)/(61): u_w = (2 w1/(3 G1)) [1 - 3 nu F0 G2/(2 F1)] tan(alpha), the generated (49).

        At nu1 = 0 (the surface node of the printed (61)) it is taken at nu = 1e-300, its
        limit: the G2 term vanishes for B ~ nu chi and stays finite for B ~ 1/(nu chi).
        """
        return float(self.P.slip(max(float(nu1), 1e-300), w1))


def w_system(M: Model, eta, nu, w_old, u_w, printed):
    """The tridiagonal system (55)-(60) of step (ii), coefficients from iteration k.

    Parameters
    ----------
    M : Model
    eta : ndarray
        The grid (53).
    nu, w_old : ndarray
        nu and w of iteration k at the nodes (the conduction F3 N = k3 w^2 and the source use them).
    u_w : float
        The slip of iteration k (the wall row (59)).
    printed : frozenset
        Keys of ``PRINTABLE`` run as printed ("57", "59" change this system).

    Returns
    -------
    ab : ndarray (3, n)
        The matrix in ``scipy.linalg.solve_banded((1, 1), ...)`` layout.
    rhs : ndarray (n,)
    """
    P = M.P
    n = eta.size
    h = np.diff(eta)
    c = M.coef(nu)
    k = c["k3"] * w_old**2                        # F3 N = k3 w^2
    N = c["G"] * w_old**2
    with np.errstate(divide="ignore", invalid="ignore"):
        src = np.where(nu > 0, N * (c["F2"] - nu * c["F0"] * P.tan_a**2 / c["F1"]), 0.0)
    hm, hp = h[:-1], h[1:]                        # h_{j-1}, h_j for j = 2..n-1
    a = (k[:-2] + k[1:-1]) / (hm * (hm + hp))
    if "57" in printed:
        hpp = np.append(h[2:], h[-1])             # h_{j+1}; at j = n-1 there is none: h_{n-1}
        cc = (k[1:-1] + k[2:]) / (hp * (hp + hpp))
    else:
        cc = (k[1:-1] + k[2:]) / (hp * (hm + hp))
    b = a + cc + src[1:-1]
    ab = np.zeros((3, n))
    rhs = np.zeros(n)
    # rows 2..n-1: a w_{j-1} - b w_j + c w_{j+1} = 0
    ab[1, 1:-1] = -b
    ab[2, :-2] = a            # sub-diagonal: entry (j, j-1) at ab[2, j-1]
    ab[0, 2:] = cc            # super-diagonal: entry (j, j+1) at ab[0, j+1]
    # wall row (59): -F3 (w2 - w1)/h1 = K_w/N_w = a + b w1, the wall's energy condition (generated;
    # the bumpy wall's (50) gives a = q_sign tan(alpha) u_w, b = -q_sign (3/2) C_w, q_sign -1 with the
    # scene's wall_energy_sign = "printed")
    F3w = c["k3"][0] / c["G"][0] if nu[0] > 0 else math.inf
    fa, fb = (float(v) for v in P.energy_flux_parts(u_w, float(phi_from_nu(max(float(nu[0]), 1e-300)))))
    ab[1, 0] = -fb / F3w + 1.0 / h[0]
    ab[0, 1] = (1.0 if "59" in printed else -1.0) / h[0]
    rhs[0] = fa / F3w
    # surface row (60): w_n - w_{n-1} = 0
    ab[1, -1] = 1.0
    ab[2, -2] = -1.0
    return ab, rhs


def banded_matvec(ab, x):
    """The product of a (3, n) banded matrix (``solve_banded((1, 1))`` layout) with x."""
    y = ab[1] * x
    y[:-1] += ab[0, 1:] * x[1:]
    y[1:] += ab[2, :-1] * x[:-1]
    return y


def _overburden(M: Model, eta, nu, N0, closure, printed):
    """N_j from the trapezoid form of (51): closure 'holdup' from the wall, 'surface' (62)."""
    cos_a = M.P.cos_a
    trap = 0.5 * np.diff(eta) * (nu[:-1] + nu[1:])
    if closure == "holdup":
        return N0 - cos_a * np.concatenate([[0.0], np.cumsum(trap)])
    sgn = -1.0 if "51" in printed else 1.0
    return sgn * cos_a * np.concatenate([np.cumsum(trap[::-1])[::-1], [0.0]])


def solve_nu(M: Model, eta, w, nu0, N0, closure, printed, tol, max_newton=200):
    """Step (iii): Newton-Raphson on (62) for nu given w.

    Parameters
    ----------
    M : Model
    eta : ndarray
    w : ndarray
        w of this sweep (relaxed by (63)).
    nu0 : ndarray
        The start (nu of iteration k); the root does not depend on it.
    N0 : float
        N(0) = m cos(alpha) (closure "holdup").
    closure : {"holdup", "surface"}
    printed : frozenset
    tol : float
        Stop at max |residual of (62)|/N0 below this.
    max_newton : int

    Returns
    -------
    (nu, ok, message)
        With closure "holdup", a Newton that does not converge falls back to the node-by-node
        bracketed solve.
    """
    from scipy.linalg import solve_banded     # SciPy where used: a census imports none of it
    P = M.P
    n = eta.size
    h = np.diff(eta)
    hc = 0.5 * P.cos_a * h
    cap = NU_M * (1.0 - 1e-12)
    nu = np.clip(np.asarray(nu0, dtype=float).copy(), 0.0, cap)
    if closure == "surface":
        nu[-1] = 0.0
    else:
        nu = np.clip(nu, 1e-300, cap)
    for it in range(max_newton):
        c = M.coef(nu)
        Gw = c["G"] * w**2
        dGw = c["dG_dnu"] * w**2
        Nq = _overburden(M, eta, nu, N0, closure, printed)
        F = Gw - Nq
        if closure == "surface":
            F[-1] = 0.0
        res = float(np.max(np.abs(F))) / N0
        if res < tol:
            return nu, True, f"Newton converged in {it} steps"
        # differenced (bidiagonal) form of F = 0
        if closure == "holdup":
            # D_1 = F_1; D_j = F_j - F_{j-1} = Gw_j - Gw_{j-1} + hc_{j-1}(nu_{j-1}+nu_j)
            D = np.concatenate([[F[0]], np.diff(F)])
            diag = dGw.copy()
            diag[1:] += hc
            sub = -dGw[:-1] + hc                  # dD_j/dnu_{j-1}, j = 2..n
            ab = np.zeros((2, n))
            ab[0] = diag
            ab[1, :-1] = sub
            step = solve_banded((1, 0), ab, D)
        else:
            # D_j = F_j - F_{j+1} = Gw_j - Gw_{j+1} - s hc_j (nu_j + nu_{j+1}), j = 1..n-1; nu_n = 0
            s = -1.0 if "51" in printed else 1.0
            D = np.concatenate([F[:-1] - F[1:], [0.0]])
            diag = np.concatenate([dGw[:-1] - s * hc, [1.0]])
            sup = np.concatenate([[0.0], -dGw[1:-1] - s * hc[:-1], [0.0]])  # dD_j/dnu_{j+1}
            ab = np.zeros((2, n))
            ab[0] = sup
            ab[1] = diag
            step = solve_banded((0, 1), ab, D)
        if not np.all(np.isfinite(step)):
            return nu, False, "Newton on (62): non-finite step"
        if closure == "holdup":
            # step in phi = ln(nu/(nu_m - nu)) (dnu/dphi = nu z), limited to |dphi| <= 4:
            # nu stays in (0, nu_m) and G, exponential in phi near packing, is tamed
            z = 1.0 - nu / NU_M
            dphi = np.clip(step / (nu * z), -4.0, 4.0)
            phi = np.log(nu) - np.log(NU_M - nu) - dphi
            nu = nu_z_from_phi(phi)[0]
        else:
            new = np.clip(nu - step, 0.0, cap)
            new[-1] = 0.0
            nu = new
    if closure == "holdup":
        return _solve_nu_marching(M, eta, w, N0)
    return nu, False, f"Newton on (62) did not converge in {max_newton} steps (residual {res:.3g})"


def _solve_nu_marching(M: Model, eta, w, N0):
    """(62) closed at the wall, node by node upward with a bracketed root (Brent): the
    fallback when the vectorised Newton fails (e.g. where the material is used up,
    N_j <= 0, and nu_j = 0 is the only admissible value)."""
    from scipy.optimize import brentq
    n = eta.size
    hc = 0.5 * M.P.cos_a * np.diff(eta)
    nu = np.zeros(n)
    R = N0
    cap = NU_M * (1.0 - 1e-13)
    for j in range(n):
        extra = hc[j - 1] if j > 0 else 0.0
        if j > 0:
            R = R - hc[j - 1] * nu[j - 1]
        if R <= 0.0:
            nu[j:] = 0.0
            break
        w2 = w[j] ** 2

        def g(x):
            return float(M.coef(np.array([x]))["G"][0]) * w2 + extra * x - R
        g_hi = g(cap)
        if not (math.isfinite(R) and math.isfinite(w2) and g_hi > 0):
            return nu, False, f"(62) has no root at node {j + 1} (w = {w[j]:.3g}, N = {R:.3g})"
        nu[j] = brentq(g, 0.0, cap, xtol=1e-300, rtol=1e-15, maxiter=200)
        R = R - extra * nu[j]          # N_j = R - extra nu_j = G_j w_j^2
    return nu, True, "(62) solved node by node (bracketed)"


def integrate_u(M: Model, eta, nu, w, u_w, printed):
    """Step (v): u from (54) (with F0 of (38) unless printed "54" or the scene's ``shear_rate``),
    by classical RK4 per interval, midpoints from a cubic spline of the integrand.

    Parameters
    ----------
    M : Model
    eta, nu, w : ndarray
    u_w : float
        The slip (61), u at the wall.
    printed : frozenset

    Returns
    -------
    ndarray
        u at the nodes.
    """
    from scipy.interpolate import CubicSpline     # SciPy where used: a census imports none of it
    c = M.coef(nu)
    with np.errstate(divide="ignore", invalid="ignore"):
        # F0 of (38), or 1 for (54) as printed: PRINTABLE "54" or the scene's shear_rate = "eq54"
        f0 = 1.0 if "54" in printed else c["F0"] / M.P.shear_factor(c)
        f = np.where(nu > 0, nu * w * M.P.tan_a / c["F1"] * f0, 0.0)
    h = np.diff(eta)
    fm = CubicSpline(eta, f)(0.5 * (eta[:-1] + eta[1:]))
    # RK4 with f(eta) only: k1 = f_j, k2 = k3 = f_mid, k4 = f_{j+1}
    inc = h / 6.0 * (f[:-1] + 4.0 * fm + f[1:])
    return u_w + np.concatenate([[0.0], np.cumsum(inc)])


def discrete_residual(M: Model, eta, nu, w, u, u_w, N0, closure, printed):
    """Largest scaled residual of the discrete equations (55)-(62) and (54) at one state.

    Each equation is scaled: the rows of (55)-(60) by their diagonal times max w, (62) by N0, the
    slip (61) by u_w, u by its largest value.

    Parameters
    ----------
    M : Model
    eta, nu, w, u : ndarray
    u_w : float
    N0 : float
    closure : {"holdup", "surface"}
    printed : frozenset

    Returns
    -------
    float
    """
    ab, rhs = w_system(M, eta, nu, w, u_w, printed)
    r_w = np.abs(banded_matvec(ab, w) - rhs) / (np.abs(ab[1]) * np.max(np.abs(w)))
    c = M.coef(nu)
    r_nu = np.abs(c["G"] * w**2 - _overburden(M, eta, nu, N0, closure, printed)) / N0
    if closure == "surface":
        r_nu = r_nu[:-1]
    j = -1 if "61" in printed else 0
    slip = M.slip(nu[j], w[0])
    r_s = abs(u_w - slip) / max(abs(u_w), 1e-300)
    r_u = np.abs(integrate_u(M, eta, nu, w, u_w, printed) - u) / max(np.max(np.abs(u)), 1e-300)
    return float(max(np.max(r_w), np.max(r_nu) if r_nu.size else 0.0, r_s, np.max(r_u)))


def _initial(M: Model, eta, guess, N0, closure, printed, nu_wall):
    """Initial state from a guess name ('dense', 'dilute'), a float (wall nu) or a profile object."""
    if callable(guess) and not isinstance(guess, str):
        prof = guess(eta)
        nu = np.clip(np.asarray(prof["nu"], float), 0.0, NU_M * (1 - 1e-9))
        w = np.asarray(prof["w"], float)
        u = np.asarray(prof["u"], float)
        if closure == "surface":
            nu[-1] = 0.0
        return nu, w, u, float(u[0])
    nw = {"dense": 0.45, "dilute": 0.05}.get(guess, guess)
    if not isinstance(nw, (int, float)) or not 0 < nw < NU_M:
        raise ValueError(f"guess = {guess!r} is not valid; allowed: 'dense', 'dilute', a wall nu in "
                         f"(0, {NU_M}), or a profile (callable eta -> dict with u, nu, w)")
    c1 = M.coef(np.array([nw]))
    w = np.full(eta.size, math.sqrt(N0 / float(c1["G"][0])))
    nu, ok, msg = solve_nu(M, eta, w, np.full(eta.size, nw), N0, "holdup", printed, 1e-12)
    if closure == "surface":
        nu[-1] = 0.0
    u_w = M.slip(nu[0], w[0])
    return nu, w, integrate_u(M, eta, nu, w, u_w, printed), u_w


def sweep(M: Model, eta, state, N0, opt: PaperOptions):
    """One sweep of steps (ii)-(v) with the under-relaxation (63)-(65): the map Phi_Theta.

    Parameters
    ----------
    M : Model
    eta : ndarray
        The grid (53).
    state : tuple
        (nu, w, u, u_w) of iteration k.
    N0 : float
        N(0) = m cos(alpha).
    opt : PaperOptions
        Its theta_w, theta_v, closure, printed and newton_tol are used.

    Returns
    -------
    (state, message) : (tuple or None, str)
        (nu, w, u, u_w) of iteration k + 1 and "", or None and why the sweep failed.
    """
    from scipy.linalg import solve_banded     # SciPy where used: a census imports none of it
    nu, w, u, u_w = state
    pr = opt.printed
    # (ii) w from (55), (59), (60) with coefficients of iteration k
    ab, rhs = w_system(M, eta, nu, w, u_w, pr)
    try:
        w_c = solve_banded((1, 1), ab, rhs)
    except (np.linalg.LinAlgError, ValueError) as e:
        return None, f"tridiagonal solve failed ({e})"
    w_new = (1 - opt.theta_w) * w + opt.theta_w * w_c                   # (63)
    if not (np.all(np.isfinite(w_new)) and np.all(w_new > 0)):
        return None, f"w left w > 0 (min {np.nanmin(w_new):.3g})"
    # (iii) nu from (62) by Newton
    nu_c, ok, nmsg = solve_nu(M, eta, w_new, nu, N0, opt.closure, pr, opt.newton_tol)
    if not ok:
        return None, nmsg
    nu_new = (1 - opt.theta_v) * nu + opt.theta_v * nu_c                 # (64)
    # (iv) slip (61)
    j = -1 if "61" in pr else 0
    uw_c = M.slip(nu_new[j], w_new[0])
    uw_new = (1 - opt.theta_v) * u_w + opt.theta_v * uw_c                # (65)
    # (v) u from (54)
    u_new = integrate_u(M, eta, nu_new, w_new, uw_new, pr)
    return (nu_new, w_new, u_new, uw_new), ""


def _iterate(M: Model, eta, state, N0, m, opt: PaperOptions):
    """Steps (ii)-(vi) until the stopping rule; returns (state, status, message, k, history)."""
    nu, w, u, u_w = state
    pr = opt.printed
    hist = {"holdup": [], "tail_mass": [], "residual": [], "change": [], "slip": []}
    status, msg = "not_converged", f"stopping rule not met in {opt.max_iter} iterations"
    k = 0
    for k in range(1, opt.max_iter + 1):
        new, why = sweep(M, eta, (nu, w, u, u_w), N0, opt)
        if new is None:
            status, msg = "failed", f"iteration {k}: {why}"
            break
        nu_new, w_new, u_new, uw_new = new
        with np.errstate(divide="ignore", invalid="ignore"):
            ch = [np.abs(x1 - x0) / np.abs(x1) for x0, x1 in
                  ((nu, nu_new), (w, w_new), (u, u_new), (np.array([u_w]), np.array([uw_new])))]
        ch = [np.where(np.isfinite(a), a, np.where(np.abs(x1 - x0) == 0, 0.0, np.inf))
              for a, (x0, x1) in zip(ch, ((nu, nu_new), (w, w_new), (u, u_new), (np.array([u_w]), np.array([uw_new]))))]
        change = float(max(np.max(a) for a in ch))
        nu, w, u, u_w = nu_new, w_new, u_new, uw_new
        hold = float(np.sum(0.5 * np.diff(eta) * (nu[:-1] + nu[1:])))
        hist["holdup"].append(hold)
        hist["tail_mass"].append(float(M.coef(nu[-1:])["G"][0] * w[-1] ** 2) / M.P.cos_a)
        hist["change"].append(change)
        hist["slip"].append(u_w)
        hist["residual"].append(discrete_residual(M, eta, nu, w, u, u_w, N0, opt.closure, pr))
        if hold < 1e-6 * m:
            if opt.closure == "surface":
                status, msg = "collapsed", (f"iteration {k}: holdup {hold:.3g} < 1e-6 m (m = {m:g}): nu -> 0, "
                                            "the trivial state")
            else:
                status, msg = "runaway", (f"iteration {k}: holdup on [0, H] {hold:.3g} < 1e-6 m (m = {m:g}): w grew "
                                          f"to {np.max(w):.3g} and the material left the grid (N_n ~ N0)")
            break
        if change < opt.tol:
            status, msg = "converged", f"stopping rule (relative change < {opt.tol:g}) met at iteration {k}"
            break
    return (nu, w, u, u_w), status, msg, k, {key: np.array(v) for key, v in hist.items()}


def first_height(M: Model, guess, m, N0, tail_tol):
    """H of the first grid of (53).

    Parameters
    ----------
    M : Model
    guess : str, float or callable
        As ``solve_paper``'s: for a profile (callable eta -> dict with nu, w), where its N = G w^2
        has fallen to tail_tol N0; for a wall nu (or "dense", "dilute"), the material at that nu
        plus five decay lengths of the isothermal tail.
    m, N0 : float
        Holdup and N(0).
    tail_tol : float

    Returns
    -------
    float
    """
    P = M.P
    nw = {"dense": 0.45, "dilute": 0.05}.get(guess, guess) if isinstance(guess, (str, float, int)) else None
    if nw is None:                      # a profile: where its N has fallen to tail_tol N0
        e = np.linspace(0.0, float(getattr(guess, "eta", [50.0])[-1]), 2000)
        pg = guess(e)
        Ng = M.coef(np.clip(pg["nu"], 0, NU_M * (1 - 1e-12)))["G"] * pg["w"] ** 2
        above = np.nonzero(Ng > tail_tol * N0)[0]
        return float(e[above[-1]]) if above.size else float(e[-1])
    c = M.coef(np.array([float(nw)]))
    wg = math.sqrt(N0 / float(c["G"][0]))
    F00 = float(M.coef(np.array([1e-8]))["F0"][0])
    return m / float(nw) + 5.0 * F00 * wg**2 / P.cos_a


def next_height(M: Model, eta, nu, w, N, N0, H, tail_tol):
    """H of the next grid from a state on ``eta``, as ``solve_paper`` restarts.

    Parameters
    ----------
    M : Model
    eta, nu, w, N : ndarray
        The grid and the state on it, N = G(nu) w^2.
    N0, H, tail_tol : float

    Returns
    -------
    float or None
        None if the tail N_n/N0 is already within [1e-2 tail_tol, tail_tol]; else H extended by
        the decay length of N at the top (dN/deta = -cos(alpha) N/(F0 w^2)) where the tail is too
        heavy, or cut where N/N0 falls to 0.1 tail_tol where it is too light.
    """
    ratio = float(N[-1] / N0)
    if tail_tol * 1e-2 <= ratio <= tail_tol:
        return None
    if ratio > tail_tol:
        # extend by the local decay length of N at the top, dN/deta = -cos(a) N/(F0 w^2)
        L = float(M.coef(nu[-1:])["F0"][0]) * w[-1] ** 2 / M.P.cos_a
        return min(H + L * math.log(ratio / (tail_tol * 0.1)), 3.0 * H)
    # cut where N/N0 falls to 0.1 tail_tol (log-linear between nodes)
    lr = np.log(np.maximum(N / N0, 1e-300))
    j = int(np.nonzero(lr > math.log(0.1 * tail_tol))[0][-1])
    t = (math.log(0.1 * tail_tol) - lr[j]) / (lr[j + 1] - lr[j])
    return max(float(eta[j] + t * (eta[j + 1] - eta[j])), 0.3 * H)


def solve_paper(scene: Scene, options: PaperOptions | None = None, guess="dilute") -> PaperResult:
    """Solve ``scene`` with the iterative scheme of §5 (see the module docstring).

    Parameters
    ----------
    scene : Scene
        Must give a holdup (a scene given by height is not supported here; use
        ``bvp_chute.studies.crosscheck.crosscheck``, which takes the holdup from collocation).
    options : PaperOptions, optional
    guess : {"dilute", "dense"}, float, or a profile
        Initial state: constant w with nu from (62) and a wall nu of 0.05 ("dilute", the
        default), 0.45 ("dense") or the given float; or any callable eta -> dict(u, nu, w)
        such as a collocation ``Solution``.  The default is "dilute" because the dense
        steady states are unstable fixed points of this iteration for every Theta (leading
        eigenvalue of a sweep +1.035 to +2.12, validation/results/scheme_stability.md):
        from any start it reaches only dilute states, or runs away.

    Returns
    -------
    PaperResult
        Check ``status`` and also ``residual`` (largest scaled residual of the discrete
        equations): the paper's stopping rule can fire on a diverging iteration when
        Theta is small (report, section C).
    """
    opt = options or PaperOptions()
    if scene.holdup is None:
        raise ValueError("the §5 scheme needs a scene with a holdup (the scene gives a height only)")
    if scene.model.concentration_gradient_flux:
        raise ValueError("the §5 scheme has no concentration-gradient flux (§4 drops it); "
                         "this scene's model keeps it")
    t0 = time.perf_counter()
    P = Problem.from_scene(scene)
    if P.wall_requirement:          # before any work: there is no state for the scheme to iterate to
        raise ValueError(f"wall = {scene.wall!r} cannot hold a steady state for this scene, so the §5 scheme has "
                         f"nothing to converge to: {P.wall_requirement}")
    M = Model(P)
    m, N0 = P.holdup, P.N0
    # first H: the given one, or the material of the guess plus its tail down to tail_tol
    H = float(opt.height) if opt.height is not None else first_height(M, guess, m, N0, opt.tail_tol)
    restarts = []
    hist_all = {"holdup": [], "tail_mass": [], "residual": [], "change": [], "slip": []}
    prev = guess
    total = 0
    for attempt in range(10):
        eta = cosine_grid(H, opt.n)
        state = _initial(M, eta, prev, N0, opt.closure, opt.printed, None)
        state, status, msg, k, hist = _iterate(M, eta, state, N0, m, opt)
        total += k
        for key in hist_all:
            hist_all[key].extend(hist[key].tolist())
        nu, w, u, u_w = state
        N = M.coef(nu)["G"] * w**2
        ratio = float(N[-1] / N0)
        restarts.append((float(H), status, k, ratio))
        if opt.height is not None or status != "converged" or opt.closure != "holdup":
            break
        H_new = next_height(M, eta, nu, w, N, N0, H, opt.tail_tol)
        if H_new is None:
            break
        prev = Profile(eta, u, nu, w)
        H = H_new
    else:
        msg += f"; H not settled after {len(restarts)} grids (N_n/N0 = {ratio:.3g})"
    hold = float(np.sum(0.5 * np.diff(eta) * (nu[:-1] + nu[1:])))
    # flow rate: trapezoid of nu u, plus the tail above H (nu u with u flat, mass N_n/cos a)
    flow = float(np.sum(0.5 * np.diff(eta) * (nu[:-1] * u[:-1] + nu[1:] * u[1:]))) + u[-1] * max(N[-1], 0) / P.cos_a
    res = discrete_residual(M, eta, nu, w, u, u_w, N0, opt.closure, opt.printed)
    success = status == "converged" and hold > 1e-6 * m
    return PaperResult(status=status, success=success, message=msg, options=opt, iterations=total,
                       height=H, eta=eta, u=u, nu=nu, w=w, N=N, slip_velocity=float(u_w),
                       surface_velocity=float(u[-1]), flow_rate=flow, wall_nu=float(nu[0]),
                       wall_w=float(w[0]), holdup=hold, holdup_target=m, tail_ratio=ratio,
                       residual=res, history={k: np.array(v) for k, v in hist_all.items()},
                       restarts=tuple(restarts), wall_time_s=time.perf_counter() - t0, scene=scene)


@dataclass(frozen=True)
class Profile:
    """A state on a grid as a guess: eta -> dict of u, nu, w, linear between nodes (exact at them),
    flat outside."""

    eta: np.ndarray
    u: np.ndarray
    nu: np.ndarray
    w: np.ndarray

    def __call__(self, e):
        e = np.clip(e, self.eta[0], self.eta[-1])
        return {k: np.interp(e, self.eta, getattr(self, k)) for k in ("u", "nu", "w")}


__all__ = ["PaperOptions", "PaperResult", "PRINTABLE", "NOT_RUNNABLE", "CLOSURES", "EXPECTED_ORDER",
           "cosine_grid", "solve_paper",
           # the pieces of one sweep, for studies of the iteration itself (studies.scheme_stability)
           "Model", "Profile", "banded_matvec", "discrete_residual", "first_height", "integrate_u", "next_height",
           "solve_nu", "sweep", "w_system"]
