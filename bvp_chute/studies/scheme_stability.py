"""Stability of the paper's own iteration (§5) at a steady state: which states can it reach?

One sweep of steps (ii)-(v) of §5 with the under-relaxation (63)-(65) is a map
x_{k+1} = Phi_Theta(x_k) of the grid state x = (w_j, nu_j, u_j, u_w) on the grid (53)
(:func:`bvp_chute.studies.paper_scheme.sweep`, the very function the scheme iterates).  A
steady state of the discrete equations (55)-(62) is a fixed point of Phi_Theta for every
Theta (relaxation does not move fixed points), and the iteration converges to it from nearby
if and only if the spectral radius rho of the Jacobian dPhi_Theta/dx there is below 1; the
residual then shrinks by rho per sweep (grows by rho if rho > 1).

The structure of the map (what the Jacobian is made of).  With Theta_w, Theta_v of (63)-(65):

* (ii)  w' = (1 - Theta_w) w + Theta_w W(nu, w, u_w), W the solution of the tridiagonal
  system (55)-(60) whose coefficients are taken at iteration k;
* (iii) nu' = (1 - Theta_v) nu + Theta_v V(w'), V(w) the root of (62) for that w (the Newton of
  step (iii) only finds it: its start nu_k does not change the root);
* (iv)  u_w' = (1 - Theta_v) u_w + Theta_v S(nu'_1, w'_1), the slip (61) (node n for the
  printed (61));
* (v)   u' = U(nu', w', u_w') by (54).

u enters none of (ii)-(iv): the u-columns of dPhi/dx are zero, so the Jacobian is block
triangular and its spectrum is that of the (w, nu, u_w) block (2n + 1 unknowns) plus n zeros;
the paper not relaxing u changes nothing.  The relaxed Jacobian is nevertheless *not*
(1 - Theta) I + Theta dPhi_1/dx: the steps are sequential (Gauss-Seidel-like), (iii) uses the
relaxed w' of the same sweep and (iv) the relaxed nu', so with Theta_w = Theta_v = Theta

    dw'   = [(1 - Theta) I + Theta W_w] dw + Theta W_nu dnu + Theta W_u du_w
    dnu'  = (1 - Theta) dnu + Theta V_w dw'
    du_w' = (1 - Theta) du_w + Theta (S_nu dnu'_1 + S_w dw'_1),

which is assembled as it stands (:func:`relaxed_jacobian`); ``naive_rho_theta`` keeps
max|1 - Theta + Theta lambda| over the eigenvalues lambda of dPhi_1/dx for comparison.  For
Theta -> 0 the map is the forward-Euler step Theta of dx/dt = Phi_J(x) - x with the *Jacobi*
form Phi_J of the sweep (every step from x_k): rho(Theta) = 1 + Theta max Re(kappa) + O(Theta^2),
kappa the eigenvalues of dPhi_J/dx - I (``small_theta_rate``), so a negative rate means that a
small enough Theta reaches the state, a positive one that no small Theta does.  At Theta = 1
every new value is a function of w' = W(x) alone, so dPhi_1/dx has rank <= n: at least n + 1 of
its 2n + 1 eigenvalues are zero.

How the Jacobian is obtained (:func:`map_jacobian`).  V_w analytically, by the implicit-function
theorem on (62): with F(nu, w) = G(nu) w^2 - N(nu), N_j = N0 - cos(alpha) trapezoid_0^eta_j nu,
V_w = -(dF/dnu)^-1 dF/dw, dF/dnu = diag(G'(nu) w^2) + cos(alpha) C (C the lower-triangular
trapezoid matrix), dF/dw = diag(2 G w).  W_w, W_nu, W_u by central finite differences of the
linear system of (ii) alone (no Newton inside, so the differences carry round-off only): of its
residual A(p) W* - b(p) at the solution W*, three node colours at a time (row i depends on the
nodes i - 1, i, i + 1 only), then dW/dp = -A^-1 d(A W* - b)/dp; the same derivative differenced
column by column (``method="columns"``, 4n + 2 solves) agrees to 2.5e-7.  The step is
``fd_step`` = 1e-5 relative: fd_step w_j in w_j and fd_step in phi_j = ln(nu_j/(nu_m - nu_j)) in
nu_j, which keeps nu_j inside (0, nu_m) near packing and in the tail (nu ~ 1e-9); the Jacobian is
repeated at ``check_step`` = 1e-4 and the difference reported (``jacobian_step_difference``, in
relative perturbations, :func:`scaled_jacobian`).  S_nu, S_w by central differences of the slip
(49)/(61).  The spectral radii are ARPACK's (:func:`leading`), the full spectrum at Theta = 1
LAPACK's.

The fixed point (:func:`fixed_point`).  The census state (its collocation profile) is
interpolated to the grid the scheme would choose for its holdup (H from the profile by
:func:`~bvp_chute.studies.paper_scheme.first_height`, then until the tail N_n/N0 at the fixed
point is in [1e-2, 1] tail_tol, as ``solve_paper`` requires: its rule
:func:`~bvp_chute.studies.paper_scheme.next_height`, and regula falsi once two grids bracket the
band) and converged there by Newton on x - Phi_1(x) = 0 with the Jacobian above (the nu part of
each step taken in phi), not by iterating the scheme (a fixed point with rho > 1 repels the
iteration).  Its distance to the census state is the scheme's discretisation error, O(n^-2).

The measurement (:func:`cross_check`): the scheme (``solve_paper``, tol off) started on the
fixed point's grid from the census state, or from the fixed point kicked along the leading
eigenvector, and the residual's factor per iteration fitted where it is above the scheme's own
floor (1e-11, the tolerance of its Newton on (62)) and in the linear regime.

What it measured: validation/results/scheme_stability.md (``python validation/scheme_stability.py``);
the module docstring of :mod:`bvp_chute.studies.paper_scheme` summarises it.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.linalg import solve_banded, solve_triangular
from scipy.sparse.linalg import ArpackError, ArpackNoConvergence, eigs

from ..model import NU_M, Scene, nu_z_from_phi
from ..solve.problem import Problem
from ..spec import Integer, Interval, check_fields
from .paper_scheme import (PRINTABLE, Model, PaperOptions, Profile, banded_matvec, cosine_grid, discrete_residual,
                           first_height, integrate_u, next_height, solve_nu, solve_paper, sweep, w_system)

#: What each option of SchemeStabilityOptions allows.
FIELDS = {
    "n": Integer(5),
    "fd_step": Interval(0.0, 1e-2),
    "check_step": Interval(0.0, 1e-1),
    "newton_tol": Interval(0.0, 1e-2),
    "max_newton": Integer(1, 200),
    "nu_tol": Interval(0.0, 1e-6),
    "tail_tol": Interval(0.0, 1.0),
    "theta_points": Integer(2, 100000),
    "theta_tol": Interval(0.0, 0.1),
}
THETA = Interval(0.0, 1.0, hi_closed=True)
#: statuses of a StabilityResult
STATUSES = ("converged", "not_converged", "failed")
#: the parts of the state an eigenvector can live in
PARTS = ("w", "nu", "slip")


@dataclass(frozen=True)
class SchemeStabilityOptions:
    """Options of :func:`scheme_stability`.

    Attributes
    ----------
    n : int
        Grid points of (53) (paper: 150).
    fd_step : float
        Relative step of the central differences of the w solve (ii) and the slip (61): a step of
        fd_step w_j in w_j, of fd_step in phi_j = ln(nu_j/(nu_m - nu_j)) for nu_j.
    check_step : float
        A second relative step: the Jacobian is repeated with it and the difference reported.
    newton_tol : float
        The Newton on x - Phi_1(x) = 0 stops when max|x - Phi_1(x)| (w, nu, u_w each scaled by
        its largest value) is below this.
    max_newton : int
    nu_tol : float
        Tolerance of the Newton of step (iii) inside the map (the scheme's ``newton_tol``; tighter
        than its default 1e-11 so that the map is evaluated to near round-off).
    tail_tol : float
        The scheme's ``tail_tol``: H is chosen so that N_n/N0 lies in [1e-2, 1] tail_tol.
    printed : frozenset
        Printed forms of §5 to run (``paper_scheme.PRINTABLE``, except "51": the surface closure
        has no flowing fixed point).
    theta_points : int
        Points of the equal-Theta scan, Theta = 1/theta_points ... 1.
    theta_grid : tuple of float
        The values of the separate (Theta_w, Theta_v) grid, each in (0, 1].
    theta_tol : float
        The ends of ``theta_range`` are bisected to this.
    """

    n: int = 150
    fd_step: float = 1e-5
    check_step: float = 1e-4
    newton_tol: float = 1e-10
    max_newton: int = 15
    nu_tol: float = 1e-14
    tail_tol: float = 1e-9
    printed: frozenset = frozenset()
    theta_points: int = 50
    theta_grid: tuple = (0.1, 0.3, 0.5, 0.7, 0.9, 1.0)
    theta_tol: float = 1e-5

    def __post_init__(self):
        check_fields(self, FIELDS)
        pr = frozenset(self.printed)
        allowed = set(PRINTABLE) - {"51"}
        if not pr <= allowed:
            raise ValueError(f"printed = {sorted(pr)!r} is not valid; allowed: subsets of {sorted(allowed)} "
                             "('51' belongs to the surface closure, which has no flowing fixed point)")
        object.__setattr__(self, "printed", pr)
        grid = tuple(self.theta_grid)
        if not grid:
            raise ValueError("theta_grid = () is not valid; allowed: a non-empty tuple of numbers in (0, 1]")
        for t in grid:
            THETA.check("theta_grid entry", t)
        object.__setattr__(self, "theta_grid", tuple(float(t) for t in grid))

    def paper(self, theta_w=1.0, theta_v=1.0, **changes) -> PaperOptions:
        """The PaperOptions of the map Phi_Theta these options study."""
        kw = dict(n=self.n, theta_w=theta_w, theta_v=theta_v, printed=self.printed, tail_tol=self.tail_tol,
                  newton_tol=self.nu_tol)
        kw.update(changes)
        return PaperOptions(**kw)


@dataclass(frozen=True)
class MapJacobian:
    """The partial derivatives of one sweep at a state (the blocks of the module docstring).

    Attributes
    ----------
    W_w, W_nu : ndarray (n, n)
        d w_solve / d w_k and d w_solve / d nu_k of step (ii).
    W_u : ndarray (n,)
        d w_solve / d u_w.
    V_w : ndarray (n, n)
        d nu / d w of (62), analytic.
    S_nu, S_w : float
        d u_w / d nu_j (j = 1, or n with the printed (61)) and d u_w / d w_1 of (61).
    slip_node : int
        Index of the nu the slip takes (0 or n - 1).
    """

    W_w: np.ndarray
    W_nu: np.ndarray
    W_u: np.ndarray
    V_w: np.ndarray
    S_nu: float
    S_w: float
    slip_node: int

    @property
    def n(self) -> int:
        return self.W_w.shape[0]


@dataclass(frozen=True)
class StabilityResult:
    """Linear stability of the §5 iteration at one steady state.

    Every number is NaN (``reachable`` None) unless ``status`` is "converged": without the fixed
    point there is no Jacobian to speak of.

    Attributes
    ----------
    status : {"converged", "not_converged", "failed"}
        Of the Newton on x - Phi_1(x) = 0.
    reason : str
        What happened, in words.
    scene : Scene
        With the census state's holdup (height None).
    state_class : str
        The census state's class (flowing, near_packed, ...).
    census_slip, census_w_top : float
        The census state's slip velocity and w_top (its label).
    n, height : int, float
        The grid (53).
    eta, w, nu, u : ndarray
        The fixed point at the nodes (NaN if not converged).
    slip_velocity : float
        u_w at the fixed point.
    converged_fixed_point : bool
    fixed_point_residual : float
        max|x - Phi_1(x)|, each of w, nu, u_w scaled by its largest value, at the fixed point.
    scheme_residual : float
        The scheme's own residual of the discrete equations (55)-(62) there (``PaperResult.residual``).
    newton_iterations : int
    map_nu_tol : float
        The tolerance of (62)'s Newton inside the map: ``nu_tol``, or the tightest power of 10 above it
        that the Newton reaches at the start (near packing, round-off in 1 - nu/nu_m bounds it).
    distance_to_census_state : float
        Largest of max_j |x_j - x_census(eta_j)| / max|x_census| over x = w, nu, u: the
        discretisation error of the scheme at this state (O(n^-2)).
    slip_difference : float
        (u_w - census slip) / census slip.
    spectral_radius : float
        rho of dPhi_1/dx (unrelaxed, Theta = 1).
    leading_eigenvalue : complex
        lambda_1, the eigenvalue of largest modulus.
    leading_vector : ndarray (2n + 1,)
        lambda_1's eigenvector on x = (w_1..w_n, nu_1..nu_n, u_w), complex, scaled so that its largest
        relative entry (w / max w, nu / max nu, u_w / |u_w|) is 1.
    leading_shares : dict
        {"w", "nu", "slip"}: share of the squared norm of lambda_1's eigenvector (each part scaled
        by its variable's largest value) in each variable.
    leading_peak_eta : dict
        {"w", "nu"}: height where that part of the eigenvector peaks.
    eigenvalues : ndarray
        Every eigenvalue of dPhi_1/dx (the (w, nu, u_w) block), by decreasing modulus.
    jacobian_step_difference : float
        max|J(fd_step) - J(check_step)| / max|J(fd_step)| for the Jacobians in relative perturbations
        (:func:`scaled_jacobian`; in nu itself, the columns of the nodes of the tail, nu ~ 1e-9, hold
        round-off of size 1e3 that no eigenvalue feels).
    eigenvalue_step_difference : float
        |lambda_1(fd_step) - lambda_1(check_step)| / |lambda_1|.
    small_theta_rate : float
        max Re(kappa), kappa the eigenvalues of dPhi_J/dx - I (Jacobi form): rho(Theta) =
        1 + Theta small_theta_rate + O(Theta^2) as Theta -> 0.
    thetas, rho_theta : ndarray
        The equal-Theta scan: rho of the relaxed Jacobian at Theta_w = Theta_v = Theta.
    naive_rho_theta : ndarray
        max|1 - Theta + Theta lambda| at the same Theta (what a simultaneous update would give).
    theta_range : tuple of (float, float)
        The intervals of Theta in (0, 1] (Theta_w = Theta_v) with rho < 1, ends refined by
        bisection (to ``theta_tol``); () if none.  A lower end 0.0 means every small Theta > 0 (backed by
        small_theta_rate < 0).
    theta_pairs : tuple of (float, float, float)
        (Theta_w, Theta_v, rho) on ``theta_grid`` x ``theta_grid``.
    reachable : bool or None
        Whether some Theta (equal, or a pair of the grid) gives rho < 1.
    best_theta, best_rho : float
        The equal Theta of the scan with the smallest rho, and that rho.
    wall_time_s : float
    options : SchemeStabilityOptions
    census_profile : callable
        The census state's collocation profile (eta -> dict of u, nu, w), flat above its domain.
    """

    status: str
    reason: str
    scene: Scene
    state_class: str
    census_slip: float
    census_w_top: float
    n: int
    height: float
    eta: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    nu: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    slip_velocity: float
    converged_fixed_point: bool
    fixed_point_residual: float
    scheme_residual: float
    newton_iterations: int
    map_nu_tol: float
    distance_to_census_state: float
    slip_difference: float
    spectral_radius: float
    leading_eigenvalue: complex
    leading_vector: np.ndarray = field(repr=False)
    leading_shares: dict
    leading_peak_eta: dict
    eigenvalues: np.ndarray = field(repr=False)
    jacobian_step_difference: float
    eigenvalue_step_difference: float
    small_theta_rate: float
    thetas: np.ndarray = field(repr=False)
    rho_theta: np.ndarray = field(repr=False)
    naive_rho_theta: np.ndarray = field(repr=False)
    theta_range: tuple
    theta_pairs: tuple
    reachable: bool | None
    best_theta: float
    best_rho: float
    wall_time_s: float
    options: SchemeStabilityOptions = field(repr=False, default=None)
    census_profile: object = field(repr=False, default=None)

    def profile(self):
        """The fixed point as a profile (eta -> dict of u, nu, w; linear between nodes, exact at them):
        a ``guess`` for ``solve_paper`` on the same grid (``PaperOptions(height=self.height)``)."""
        return Profile(self.eta, self.u, self.nu, self.w)

    def summary(self) -> dict:
        """JSON-ready scalars."""
        def f(v):
            if isinstance(v, complex):
                return [f(v.real), f(v.imag)]
            return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v
        keys = ("status", "reason", "state_class", "census_slip", "census_w_top", "n", "height", "slip_velocity",
                "converged_fixed_point", "fixed_point_residual", "scheme_residual", "newton_iterations", "map_nu_tol",
                "distance_to_census_state", "slip_difference", "spectral_radius", "leading_eigenvalue",
                "leading_shares", "leading_peak_eta", "jacobian_step_difference", "eigenvalue_step_difference",
                "small_theta_rate", "theta_range", "reachable", "best_theta", "best_rho", "wall_time_s")
        d = {k: f(getattr(self, k)) for k in keys}
        d["leading_shares"] = {k: f(v) for k, v in self.leading_shares.items()}
        d["leading_peak_eta"] = {k: f(v) for k, v in self.leading_peak_eta.items()}
        d["theta_range"] = [list(t) for t in self.theta_range]
        d["theta_pairs"] = [list(t) for t in self.theta_pairs]
        return d


# ---------------------------------------------------------------------------------------------
# the blocks of the Jacobian
# ---------------------------------------------------------------------------------------------
def _w_solve(M, eta, nu, w, u_w, printed):
    ab, rhs = w_system(M, eta, nu, w, u_w, printed)
    return solve_banded((1, 1), ab, rhs)


def _slip_node(printed) -> int:
    return -1 if "61" in printed else 0


def map_jacobian(M: Model, eta, nu, w, u_w, printed=frozenset(), step: float = 1e-5,
                 method: str = "colored") -> MapJacobian:
    """The partial derivatives of one sweep (module docstring) at the state (nu, w, u_w).

    Parameters
    ----------
    M : paper_scheme.Model
    eta : ndarray
        The grid (53).
    nu, w : ndarray
    u_w : float
    printed : frozenset
        Printed forms of §5 (``paper_scheme.PRINTABLE``).
    step : float
        Relative step of the central differences: fd_step w_j in w_j, fd_step in
        phi_j = ln(nu_j/(nu_m - nu_j)) for nu_j, and of the slip (61).
    method : {"colored", "columns"}
        How d W/d(w, nu, u_w) of step (ii) is differenced.  "columns": the solve of (55)-(60)
        repeated for every perturbed unknown (4n + 2 solves).  "colored" (the default, the same
        derivative in 14 evaluations): with W* the solution, W = W* - A^-1 dr for the residual
        r = A(p) W* - b(p) of the system, whose row i depends on the coefficients of nodes
        i - 1, i, i + 1 only (the wall row on nu_1 and u_w); the nodes j = c (mod 3) are
        perturbed together for c = 0, 1, 2, each row seeing one of them, and
        dW/dp = -A^-1 dr/dp with one banded solve.

    Returns
    -------
    MapJacobian
    """
    if method not in ("colored", "columns"):
        raise ValueError(f"method = {method!r} is not valid; allowed: 'colored', 'columns'")
    n = eta.size
    nu = np.asarray(nu, float)
    w = np.asarray(w, float)
    d_w = step * w
    d_nu = step * nu * (1.0 - nu / NU_M)            # a step of `step` in phi = ln(nu/(nu_m - nu))
    d_u = step * max(abs(u_w), 1e-3 * float(np.max(np.abs(w))))
    if method == "columns":
        W_w = np.empty((n, n))
        W_nu = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = d_w[j]
            W_w[:, j] = (_w_solve(M, eta, nu, w + e, u_w, printed) - _w_solve(M, eta, nu, w - e, u_w, printed)) \
                / (2 * d_w[j])
            e[j] = d_nu[j]
            W_nu[:, j] = (_w_solve(M, eta, nu + e, w, u_w, printed) - _w_solve(M, eta, nu - e, w, u_w, printed)) \
                / (2 * d_nu[j])
        W_u = (_w_solve(M, eta, nu, w, u_w + d_u, printed) - _w_solve(M, eta, nu, w, u_w - d_u, printed)) / (2 * d_u)
    else:
        ab, rhs = w_system(M, eta, nu, w, u_w, printed)
        Ws = solve_banded((1, 1), ab, rhs)

        def resid(nu_, w_, uw_):
            a_, b_ = w_system(M, eta, nu_, w_, uw_, printed)
            return banded_matvec(a_, Ws) - b_

        rows = np.arange(n)
        D_w = np.zeros((n, n))
        D_nu = np.zeros((n, n))
        for col in range(3):
            mask = (np.arange(n) % 3) == col
            # the perturbed node row i sees: the one of i - 1, i, i + 1 that is = col (mod 3)
            node = np.clip(rows - 1 + ((col - (rows - 1)) % 3), 0, n - 1)
            seen = (node % 3 == col) & (np.abs(node - rows) <= 1)
            for D, d, which in ((D_w, d_w, "w"), (D_nu, d_nu, "nu")):
                e = np.where(mask, d, 0.0)
                if which == "w":
                    dr = (resid(nu, w + e, u_w) - resid(nu, w - e, u_w)) / 2.0
                else:
                    dr = (resid(nu + e, w, u_w) - resid(nu - e, w, u_w)) / 2.0
                D[rows[seen], node[seen]] = dr[seen] / d[node[seen]]
        dr_u = (resid(nu, w, u_w + d_u) - resid(nu, w, u_w - d_u)) / (2 * d_u)
        W_w = -solve_banded((1, 1), ab, D_w)
        W_nu = -solve_banded((1, 1), ab, D_nu)
        W_u = -solve_banded((1, 1), ab, dr_u)
    P = M.P
    # (62): F = G(nu) w^2 - N0 + cos(a) C nu = 0; dF/dnu = diag(G' w^2) + cos(a) C, dF/dw = diag(2 G w)
    c = M.coef(nu)
    h = np.diff(eta)
    C = np.zeros((n, n))
    for k in range(n):                      # d trapezoid_0^eta_j / d nu_k = h_{k-1}/2 [1 <= k <= j] + h_k/2 [k <= j-1]
        if k >= 1:
            C[k:, k] += 0.5 * h[k - 1]
        if k <= n - 2:
            C[k + 1:, k] += 0.5 * h[k]
    dF_dnu = np.diag(c["dG_dnu"] * w**2) + P.cos_a * C
    V_w = -solve_triangular(dF_dnu, np.diag(2.0 * c["G"] * w), lower=True)
    j = _slip_node(printed)
    nj, w1 = float(nu[j]), float(w[0])
    d = step * nj * (1.0 - nj / NU_M)
    S_nu = (M.slip(nj + d, w1) - M.slip(nj - d, w1)) / (2 * d)
    d = step * abs(w1)
    S_w = (M.slip(nj, w1 + d) - M.slip(nj, w1 - d)) / (2 * d)
    return MapJacobian(W_w=W_w, W_nu=W_nu, W_u=W_u, V_w=V_w, S_nu=float(S_nu), S_w=float(S_w),
                       slip_node=j % n)


def relaxed_jacobian(J: MapJacobian, theta_w: float = 1.0, theta_v: float = 1.0) -> np.ndarray:
    """d Phi_Theta / dx for x = (w_1..w_n, nu_1..nu_n, u_w), the sequential sweep (ii)-(iv) with
    (63)-(65) (module docstring); u is left out (its columns are zero, its eigenvalues 0).

    Parameters
    ----------
    J : MapJacobian
    theta_w, theta_v : float
        In (0, 1].

    Returns
    -------
    ndarray (2n + 1, 2n + 1)
    """
    tw = THETA.check("theta_w", theta_w)
    tv = THETA.check("theta_v", theta_v)
    n = J.n
    Rw = np.hstack([(1 - tw) * np.eye(n) + tw * J.W_w, tw * J.W_nu, tw * J.W_u[:, None]])
    Rn = tv * (J.V_w @ Rw)
    Rn[:, n:2 * n] += (1 - tv) * np.eye(n)
    Ru = tv * (J.S_nu * Rn[J.slip_node] + J.S_w * Rw[0])
    Ru[2 * n] += 1 - tv
    return np.vstack([Rw, Rn, Ru[None, :]])


def jacobi_jacobian(J: MapJacobian) -> np.ndarray:
    """d Phi_J / dx of the Jacobi form of the sweep (every step from x_k): its eigenvalues less 1
    are the kappa of rho(Theta) = 1 + Theta max Re(kappa) + O(Theta^2) (module docstring)."""
    n = J.n
    Z = np.zeros((n, n))
    top = np.hstack([J.W_w, J.W_nu, J.W_u[:, None]])
    mid = np.hstack([J.V_w, Z, np.zeros((n, 1))])
    bot = np.zeros((1, 2 * n + 1))
    bot[0, 0] = J.S_w
    bot[0, n + J.slip_node] = J.S_nu
    return np.vstack([top, mid, bot])


def leading(A: np.ndarray, vectors: bool = False):
    """The eigenvalue of largest modulus of A (and its eigenvector if ``vectors``).

    By ARPACK (``scipy.sparse.linalg.eigs``, the 6 of largest modulus, a fixed start vector, to
    machine precision, 50 restarts at most): on these matrices it agrees with the dense eigenvalues
    to 1e-15 and is 10-100 times faster than LAPACK's dense solver when that one's threads contend on
    a loaded machine.  The dense solver is the fallback where ARPACK does not converge (eigenvalues
    clustered at 1 - Theta where Theta_w != Theta_v), and for small matrices.
    """
    N = A.shape[0]
    if N > 20:
        try:
            v0 = np.random.default_rng(0).standard_normal(N)
            out = eigs(A, k=6, which="LM", return_eigenvectors=vectors, ncv=min(N - 1, 40), tol=0.0, v0=v0,
                       maxiter=50)
            lam, vec = out if vectors else (out, None)
            i = int(np.argmax(np.abs(lam)))
            return (complex(lam[i]), vec[:, i]) if vectors else complex(lam[i])
        except (ArpackNoConvergence, ArpackError):
            pass
    if vectors:
        lam, vec = np.linalg.eig(A)
        i = int(np.argmax(np.abs(lam)))
        return complex(lam[i]), vec[:, i]
    lam = np.linalg.eigvals(A)
    return complex(lam[int(np.argmax(np.abs(lam)))])


def _rightmost(A: np.ndarray) -> float:
    """max Re(eigenvalue) of A (ARPACK as :func:`leading`, dense as the fallback)."""
    N = A.shape[0]
    if N > 20:
        try:
            v0 = np.random.default_rng(0).standard_normal(N)
            lam = eigs(A, k=6, which="LR", return_eigenvectors=False, ncv=min(N - 1, 40), tol=0.0, v0=v0,
                       maxiter=50)
            return float(np.max(np.real(lam)))
        except (ArpackNoConvergence, ArpackError):
            pass
    return float(np.max(np.real(np.linalg.eigvals(A))))


def spectral_radius(A: np.ndarray) -> float:
    """max |eigenvalue| of A (:func:`leading`)."""
    return abs(leading(A))


# ---------------------------------------------------------------------------------------------
# the fixed point
# ---------------------------------------------------------------------------------------------
def _pack(w, nu, u_w):
    return np.concatenate([w, nu, [u_w]])


def _unpack(x, n):
    return x[:n], x[n:2 * n], float(x[2 * n])


def _scaled(r, x, n):
    """max |r| with w, nu, u_w each scaled by its largest value in x."""
    w, nu, uw = _unpack(x, n)
    rw, rn, ru = _unpack(r, n)
    return float(max(np.max(np.abs(rw)) / np.max(np.abs(w)), np.max(np.abs(rn)) / np.max(np.abs(nu)),
                     abs(ru) / max(abs(uw), 1e-300)))


def _map(M, eta, x, N0, popt):
    """Phi_Theta(x) on x = (w, nu, u_w) (Theta and the tolerance of (62) from ``popt``), or None where the
    sweep fails or x is outside w > 0, 0 < nu < nu_m."""
    n = eta.size
    w, nu, uw = _unpack(x, n)
    if not (np.all(np.isfinite(x)) and np.all(w > 0) and np.all(nu > 0) and np.all(nu < NU_M)):
        return None
    new, _ = sweep(M, eta, (nu, w, None, uw), N0, popt)
    if new is None:
        return None
    nu1, w1, _, uw1 = new
    return _pack(w1, nu1, uw1)


def _nu_tol(M, eta, x, N0, opt: SchemeStabilityOptions):
    """The tightest tolerance of (62)'s Newton, from ``opt.nu_tol`` up by factors of 10 to the scheme's
    1e-11, that the Newton reaches at x (near packing round-off in z = 1 - nu/nu_m bounds it)."""
    n = eta.size
    w, nu, _ = _unpack(x, n)
    tol = opt.nu_tol
    while tol < 1e-11:
        _, ok, msg = solve_nu(M, eta, w, nu, N0, "holdup", opt.printed, tol)
        if ok and msg.startswith("Newton converged"):
            return tol
        tol *= 10.0
    return max(tol, opt.nu_tol)


def _newton(M, eta, x, N0, opt: SchemeStabilityOptions):
    """Newton on x - Phi_1(x) = 0 with backtracking; returns (x, residual, iterations, ok, reason, nu_tol)."""
    n = eta.size
    nu_tol = _nu_tol(M, eta, x, N0, opt)
    popt = opt.paper(newton_tol=nu_tol)
    f = _map(M, eta, x, N0, popt)
    if f is None:
        return x, math.nan, 0, False, "the scheme's sweep fails at the interpolated census state", nu_tol
    r = x - f
    res = _scaled(r, x, n)
    for it in range(1, opt.max_newton + 1):
        if res < opt.newton_tol:
            return x, res, it - 1, True, f"Newton converged in {it - 1} steps (residual {res:.2g})", nu_tol
        w, nu, uw = _unpack(x, n)
        J = relaxed_jacobian(map_jacobian(M, eta, nu, w, uw, opt.printed, opt.fd_step))
        try:
            dx = np.linalg.solve(np.eye(2 * n + 1) - J, -r)
        except np.linalg.LinAlgError:
            return (x, res, it, False, "I - dPhi_1/dx is singular at the iterate (a fold of the discrete problem?)",
                    nu_tol)
        dphi = dx[n:2 * n] / (nu * (1.0 - nu / NU_M))    # the nu part of the step taken in phi: nu stays in (0, nu_m)
        phi = np.log(nu) - np.log(NU_M - nu)
        lam = 1.0
        for _ in range(12):
            xt = x + lam * dx
            xt[n:2 * n] = nu_z_from_phi(phi + lam * dphi)[0]
            ft = _map(M, eta, xt, N0, popt)
            if ft is not None:
                rt = xt - ft
                rest = _scaled(rt, xt, n)
                if rest < res or rest < opt.newton_tol:
                    break
            lam *= 0.5
        else:
            return (x, res, it, False, f"Newton stalled at step {it}: no decrease along the step (residual {res:.2g})",
                    nu_tol)
        x, r, res = xt, rt, rest
    if res < opt.newton_tol:
        return x, res, opt.max_newton, True, f"Newton converged in {opt.max_newton} steps (residual {res:.2g})", nu_tol
    return x, res, opt.max_newton, False, (f"Newton did not reach {opt.newton_tol:g} in {opt.max_newton} steps "
                                          f"(residual {res:.2g})"), nu_tol


class _Clipped:
    """A collocation profile evaluated with eta clipped to its domain (flat above it)."""

    def __init__(self, sol):
        self.sol = sol
        self.eta = np.asarray(sol.eta, float)

    def __call__(self, e):
        return self.sol(np.clip(np.asarray(e, float), self.eta[0], self.eta[-1]))


def _start(eta, prof):
    p = prof(eta)
    nu = np.clip(np.asarray(p["nu"], float), 1e-300, NU_M * (1 - 1e-9))
    w = np.asarray(p["w"], float)
    return _pack(w, nu, float(p["u"][0]))


def scaled_jacobian(A, w, nu, u_w):
    """D^-1 A D with D = diag(max w, nu (1 - nu/nu_m), |u_w|): the Jacobian of a sweep (x = (w, nu, u_w),
    :func:`relaxed_jacobian`) in relative perturbations, dw/max w, dphi = dnu/(nu (1 - nu/nu_m)) and
    du_w/|u_w|, where entries of very different size are comparable.  Same eigenvalues."""
    D = np.concatenate([np.full(w.size, float(np.max(np.abs(w)))), nu * (1.0 - nu / NU_M), [abs(u_w)]])
    return A * D[None, :] / D[:, None]


def _step_difference(A1, A2, w, nu, u_w):
    S1, S2 = scaled_jacobian(A1, w, nu, u_w), scaled_jacobian(A2, w, nu, u_w)
    return float(np.max(np.abs(S1 - S2)) / np.max(np.abs(S1)))


def _height_search(M, eta, nu, w, N, N0, H, tail_tol, done):
    """The next H in the search for N_n/N0 in [1e-2, 1] tail_tol at the fixed point.

    solve_paper's rule (:func:`~bvp_chute.studies.paper_scheme.next_height`: extend by the decay
    length of N at the top, or cut where N/N0 = 0.1 tail_tol) until the converged grids ``done``
    (H, N_n/N0) bracket the band; then regula falsi on ln(N_n/N0) to 0.1 tail_tol between
    the closest bracket (kept within its inner 80 %).  The rule alone can oscillate on a dense state,
    whose N falls at the top by its sharp surface layer, not by the isothermal tail it extrapolates.
    """
    target = math.log(0.1 * tail_tol)
    heavy = [d for d in done if d[1] > tail_tol]
    light = [d for d in done if d[1] < 1e-2 * tail_tol]
    pairs = [(a, b) for a in heavy for b in light if a[0] < b[0]]
    if pairs:
        a, b = min(pairs, key=lambda p: p[1][0] - p[0][0])
        la, lb = math.log(max(a[1], 1e-300)), math.log(max(b[1], 1e-300))
        t = min(max((la - target) / (la - lb), 0.1), 0.9)
        return a[0] + t * (b[0] - a[0])
    if not np.all(np.isfinite(N)) or not np.all(N[:-1] > 0):
        return None
    return next_height(M, eta, nu, w, N, N0, H, tail_tol)


def _distance(eta, w, nu, u, prof):
    p = prof(eta)
    return float(max(np.max(np.abs(a - p[k])) / np.max(np.abs(p[k])) for k, a in (("w", w), ("nu", nu), ("u", u))))


# ---------------------------------------------------------------------------------------------
# the study
# ---------------------------------------------------------------------------------------------
def _theta_boundary(J, lo, hi, tol=1e-5):
    """Theta in [lo, hi] where rho(Theta) - 1 changes sign, by bisection (lo = 0 is taken as 1e-9)."""
    lo = max(lo, 1e-9)
    f_lo = spectral_radius(relaxed_jacobian(J, lo, lo)) - 1.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        f = spectral_radius(relaxed_jacobian(J, mid, mid)) - 1.0
        if (f < 0) == (f_lo < 0):
            lo, f_lo = mid, f
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _theta_range(J, thetas, rho, rate, tol):
    """The intervals of Theta in (0, 1] with rho < 1 from the scan, Theta -> 0 decided by ``rate``."""
    t = np.concatenate([[0.0], thetas])
    below = np.concatenate([[rate < 0], rho < 1.0])
    out, k = [], 0
    while k < t.size:
        if not below[k]:
            k += 1
            continue
        s0 = k
        while k + 1 < t.size and below[k + 1]:
            k += 1
        lo = 0.0 if s0 == 0 else _theta_boundary(J, float(t[s0 - 1]), float(t[s0]), tol)
        hi = 1.0 if k == t.size - 1 else _theta_boundary(J, float(t[k]), float(t[k + 1]), tol)
        out.append((float(lo), float(hi)))
        k += 1
    return tuple(out)


def _nan_result(fp, t0):
    """The StabilityResult of a fixed point that did not converge: its status and reason, no numbers."""
    nan = np.full(fp.n, math.nan)
    return StabilityResult(
        status=fp.status, reason=fp.reason, scene=fp.scene, state_class=fp.state_class, census_slip=fp.census_slip,
        census_w_top=fp.census_w_top, n=fp.n, height=fp.height, eta=fp.eta, w=nan, nu=nan, u=nan,
        slip_velocity=math.nan, converged_fixed_point=False, fixed_point_residual=fp.residual,
        scheme_residual=math.nan, newton_iterations=fp.newton_iterations, map_nu_tol=fp.map_nu_tol,
        distance_to_census_state=math.nan, slip_difference=math.nan, spectral_radius=math.nan,
        leading_eigenvalue=complex(math.nan, math.nan), leading_vector=np.array([]),
        leading_shares={k: math.nan for k in PARTS},
        leading_peak_eta={"w": math.nan, "nu": math.nan}, eigenvalues=np.array([]),
        jacobian_step_difference=math.nan, eigenvalue_step_difference=math.nan, small_theta_rate=math.nan,
        thetas=np.array([]), rho_theta=np.array([]), naive_rho_theta=np.array([]), theta_range=(), theta_pairs=(),
        reachable=None, best_theta=math.nan, best_rho=math.nan, wall_time_s=time.perf_counter() - t0,
        options=fp.options, census_profile=fp.census_profile)


@dataclass(frozen=True)
class FixedPoint:
    """A census state converged as a fixed point of the unrelaxed sweep Phi_1 on the scheme's grid.

    Attributes
    ----------
    status : {"converged", "not_converged", "failed"}
    reason : str
        Every grid tried (H, what the Newton did, N_n/N0).
    scene : Scene
        With the state's holdup (height None).
    state_class, census_slip, census_w_top
        Of the census state.
    n, height
        The grid (53).
    eta, w, nu, u : ndarray
        The fixed point at the nodes (the last iterate if not converged).
    slip_velocity : float
    residual : float
        max|x - Phi_1(x)| (w, nu, u_w each scaled by its largest value).
    scheme_residual : float
        The scheme's residual of (55)-(62) there (NaN if not converged).
    newton_iterations : int
    map_nu_tol : float
        Tolerance of (62)'s Newton inside the map.
    distance_to_census_state : float
        max over w, nu, u of max_j |x_j - x_census(eta_j)| / max|x_census| (NaN if not converged).
    slip_difference : float
        (u_w - census slip) / census slip (NaN if not converged).
    census_profile : callable
        The census state's collocation profile (eta -> dict of u, nu, w), flat above its domain.
    options : SchemeStabilityOptions
    """

    status: str
    reason: str
    scene: Scene
    state_class: str
    census_slip: float
    census_w_top: float
    n: int
    height: float
    eta: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    nu: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    slip_velocity: float
    residual: float
    scheme_residual: float
    newton_iterations: int
    map_nu_tol: float
    distance_to_census_state: float
    slip_difference: float
    census_profile: object = field(repr=False)
    options: SchemeStabilityOptions = field(repr=False)

    @property
    def converged(self) -> bool:
        return self.status == "converged"


def _checked(scene, state, options):
    """(options, scene at the state's holdup, Problem) or ValueError, before any work."""
    opt = options if options is not None else SchemeStabilityOptions()
    if not isinstance(opt, SchemeStabilityOptions):
        raise ValueError(f"options = {opt!r} is not valid; allowed: a SchemeStabilityOptions or None")
    if not hasattr(state, "verdict") or not hasattr(state, "holdup"):
        raise ValueError(f"state = {state!r} is not valid; allowed: a CensusState (census(scene).states)")
    sol = getattr(state, "solution", None)
    if sol is None or getattr(sol, "profiles", None) is None:
        why = "no polish" if sol is None else f"polish status {sol.status!r}"
        raise ValueError(f"state.solution = {why} is not valid; allowed: a census state whose collocation polish "
                         "converged (it carries the profile the fixed point is started from)")
    m = float(state.holdup)
    if not (math.isfinite(m) and m > 0):
        raise ValueError(f"state.holdup = {m!r} is not valid; allowed: holdup > 0")
    if scene.model.concentration_gradient_flux:
        raise ValueError("scene.model.concentration_gradient_flux = True is not valid; allowed: False (the §5 "
                         "scheme has no concentration-gradient flux, §4 drops it)")
    sc = scene.with_(holdup=m, height=None)
    P = Problem.from_scene(sc)
    if P.wall_requirement:
        raise ValueError(f"scene.wall = {scene.wall!r} is not valid here: it cannot hold a steady state "
                         f"({P.wall_requirement})")
    return opt, sc, P


def fixed_point(scene: Scene, state, options: SchemeStabilityOptions | None = None) -> FixedPoint:
    """Step (a): the census state on the scheme's grid, converged by Newton on x - Phi_1(x) = 0.

    The grid is the one ``solve_paper`` would choose from the state's profile for its holdup (H by
    :func:`~bvp_chute.studies.paper_scheme.first_height`; then, until N_n/N0 at the fixed point is
    in [1e-2, 1] tail_tol, by :func:`_height_search`); on each grid the Newton starts from the census
    profile interpolated to the nodes (module docstring).

    Parameters
    ----------
    scene : Scene
        The scene of the census (a holdup or a height; the state's own holdup is used).
    state : CensusState
        One of ``census(scene).states`` whose collocation polish converged (``state.solution``).
    options : SchemeStabilityOptions, optional

    Returns
    -------
    FixedPoint
        ``status`` "converged", or "not_converged"/"failed" with the reason (its numbers are then NaN).

    Raises
    ------
    ValueError
        Before any work: options of the wrong type, a state without a collocation profile, a scene
        the §5 scheme cannot run (concentration-gradient flux, a wall that holds no steady state).
    """
    opt, sc, P = _checked(scene, state, options)
    M = Model(P)
    N0, m, n = P.N0, P.holdup, opt.n
    prof = _Clipped(state.solution)
    H = first_height(M, state.solution, m, N0, opt.tail_tol)
    newton_it, grids, done = 0, [], []          # done: (H, N_n/N0) of the converged grids
    lo_band, hi_band = 1e-2 * opt.tail_tol, opt.tail_tol
    status = "not_converged"
    for _ in range(12):
        eta = cosine_grid(H, n)
        x, fp_res, k, ok, reason, nu_tol = _newton(M, eta, _start(eta, prof), N0, opt)
        newton_it += k
        w, nu, uw = _unpack(x, n)
        N = M.coef(nu)["G"] * w**2
        ratio = float(N[-1] / N0)
        grids.append(f"H = {H:.6g}: {reason}, N_n/N0 = {ratio:.2g}")
        if ok:
            if lo_band <= ratio <= hi_band:
                status = "converged"
                break
            done.append((H, ratio))
        # after a Newton that did not converge, another grid only if it came close (1e-6): then the tail
        # at the top is what it could not settle (a dense state's N can fall below the band there)
        H_new = _height_search(M, eta, nu, w, N, N0, H, opt.tail_tol, done) if ok or fp_res < 1e-6 else None
        if H_new is None:
            status = "not_converged" if math.isfinite(fp_res) else "failed"
            break
        H = H_new               # every grid starts from the census profile (within O(n^-2) of its fixed point)
    else:
        grids.insert(0, "H not settled in 12 grids")
    u = integrate_u(M, eta, nu, w, uw, opt.printed)
    conv = status == "converged"
    return FixedPoint(
        status=status, reason="; ".join(grids), scene=sc, state_class=state.verdict,
        census_slip=float(state.slip_velocity), census_w_top=float(state.w_top), n=n, height=float(H), eta=eta,
        w=w, nu=nu, u=u, slip_velocity=uw, residual=fp_res,
        scheme_residual=discrete_residual(M, eta, nu, w, u, uw, N0, "holdup", opt.printed) if conv else math.nan,
        newton_iterations=newton_it, map_nu_tol=nu_tol,
        distance_to_census_state=_distance(eta, w, nu, u, prof) if conv else math.nan,
        slip_difference=(uw - float(state.slip_velocity)) / abs(float(state.slip_velocity)) if conv else math.nan,
        census_profile=prof, options=opt)


def scheme_stability(scene: Scene, state, options: SchemeStabilityOptions | None = None) -> StabilityResult:
    """Linear stability of the §5 iteration at a census state (module docstring): (a) the fixed point
    (:func:`fixed_point`), (b) the Jacobian of Phi_1 there and its spectrum, (c) the relaxed map.

    Parameters
    ----------
    scene : Scene
        The scene of the census (a holdup or a height; the state's own holdup is used).
    state : CensusState
        One of ``census(scene).states``, with its collocation polish (``state.solution``
        converged, so that it has a profile).
    options : SchemeStabilityOptions, optional

    Returns
    -------
    StabilityResult
        ``status`` "converged" with every number, or "not_converged"/"failed" with NaN numbers
        and the reason.

    Raises
    ------
    ValueError
        Before any work: as :func:`fixed_point`.
    """
    t0 = time.perf_counter()
    fp = fixed_point(scene, state, options)
    opt, sc, n = fp.options, fp.scene, fp.n
    if not fp.converged:
        return _nan_result(fp, t0)
    M = Model(Problem.from_scene(sc))
    eta, w, nu, uw = fp.eta, fp.w, fp.nu, fp.slip_velocity
    # (b) the Jacobian of Phi_1, checked at a second step
    J = map_jacobian(M, eta, nu, w, uw, opt.printed, opt.fd_step)
    J2 = map_jacobian(M, eta, nu, w, uw, opt.printed, opt.check_step)
    A1, A2 = relaxed_jacobian(J), relaxed_jacobian(J2)
    lam, vec = np.linalg.eig(A1)
    order = np.argsort(-np.abs(lam), kind="stable")
    lam, vec = lam[order], vec[:, order]
    lam1 = complex(lam[0])
    lam1_b = leading(A2)
    v = vec[:, 0]
    v_w, v_n, v_u = np.abs(v[:n]) / np.max(np.abs(w)), np.abs(v[n:2 * n]) / np.max(nu), abs(v[2 * n]) / abs(uw)
    top = float(max(np.max(v_w), np.max(v_n), v_u))
    v, v_w, v_n, v_u = v / top, v_w / top, v_n / top, v_u / top
    tot = float(np.sum(v_w**2) + np.sum(v_n**2) + v_u**2)
    shares = {"w": float(np.sum(v_w**2)) / tot, "nu": float(np.sum(v_n**2)) / tot, "slip": float(v_u**2) / tot}
    peaks = {"w": float(eta[int(np.argmax(v_w))]), "nu": float(eta[int(np.argmax(v_n))])}
    rate = _rightmost(jacobi_jacobian(J)) - 1.0
    # (c) relaxation
    thetas = np.arange(1, opt.theta_points + 1) / opt.theta_points
    rho_t = np.array([spectral_radius(relaxed_jacobian(J, t, t)) for t in thetas])
    naive = np.array([float(np.max(np.abs(1 - t + t * lam))) for t in thetas])
    pairs = tuple((tw, tv, spectral_radius(relaxed_jacobian(J, tw, tv))) for tw in opt.theta_grid
                  for tv in opt.theta_grid)
    trange = _theta_range(J, thetas, rho_t, rate, opt.theta_tol)
    reachable = bool(trange) or any(p[2] < 1.0 for p in pairs)
    ib = int(np.argmin(rho_t))
    return StabilityResult(
        status="converged", reason=fp.reason, scene=sc, state_class=fp.state_class, census_slip=fp.census_slip,
        census_w_top=fp.census_w_top, n=n, height=fp.height, eta=eta, w=w, nu=nu, u=fp.u, slip_velocity=uw,
        converged_fixed_point=True, fixed_point_residual=fp.residual, scheme_residual=fp.scheme_residual,
        newton_iterations=fp.newton_iterations, map_nu_tol=fp.map_nu_tol,
        distance_to_census_state=fp.distance_to_census_state, slip_difference=fp.slip_difference,
        spectral_radius=float(abs(lam1)), leading_eigenvalue=lam1, leading_vector=v, leading_shares=shares,
        leading_peak_eta=peaks,
        eigenvalues=lam, jacobian_step_difference=_step_difference(A1, A2, w, nu, uw),
        eigenvalue_step_difference=min(abs(lam1_b - lam1), abs(lam1_b - lam1.conjugate())) / abs(lam1),
        small_theta_rate=rate, thetas=thetas,
        rho_theta=rho_t, naive_rho_theta=naive, theta_range=trange, theta_pairs=pairs, reachable=reachable,
        best_theta=float(thetas[ib]), best_rho=float(rho_t[ib]), wall_time_s=time.perf_counter() - t0, options=opt,
        census_profile=fp.census_profile)


# ---------------------------------------------------------------------------------------------
# the cross-check: iterate the scheme and watch the residual
# ---------------------------------------------------------------------------------------------
#: where cross_check starts the scheme
STARTS = ("census", "kicked", "fixed_point")


@dataclass(frozen=True)
class CrossCheck:
    """The scheme run from a state on the fixed point's grid, its residual against the prediction.

    Attributes
    ----------
    theta_w, theta_v : float
    start : {"census", "kicked", "fixed_point"}
        See :func:`cross_check`.
    predicted : float
        rho of the relaxed Jacobian at (theta_w, theta_v).
    measured : float
        exp(slope) of a least-squares line through ln(residual) over ``window``: the residual's
        factor per iteration (NaN if the window has fewer than ``min_window`` iterations).
    window : (int, int) or ()
        First and last iteration (1-based) of the fit: the longest run of iterations after ``skip``
        with the residual between ``lo`` and ``hi``.
    relative_error : float
        measured / predicted - 1.
    status : str
        solve_paper's status at the end.
    iterations : int
    residual : ndarray
        The scheme's residual of the discrete equations per iteration (``PaperResult.history``).
    distance_to_fixed_point : float
        At the end: max over w, nu of max_j |x_j - x*_j| / max|x*| (NaN if the grid changed).
    """

    theta_w: float
    theta_v: float
    start: str
    predicted: float
    measured: float
    window: tuple
    relative_error: float
    status: str
    iterations: int
    residual: np.ndarray = field(repr=False)
    distance_to_fixed_point: float


def cross_check(result: StabilityResult, theta_w: float = 1.0, theta_v: float | None = None,
                start: str = "census", iterations: int = 200, kick: float | None = None, lo: float = 1e-11,
                hi: float = 1e-4, skip: int = 3, min_window: int = 8) -> CrossCheck:
    """Run the scheme (``solve_paper``) on the fixed point's grid and fit its residual's growth or decay.

    Parameters
    ----------
    result : StabilityResult
        A converged one.
    theta_w, theta_v : float
        Relaxation (63)-(65), in (0, 1]; theta_v defaults to theta_w.
    start : {"census", "kicked", "fixed_point"}
        "census": the census state's profile interpolated to the grid (the state as the guess; its
        O(n^-2) distance to the fixed point seeds every mode).  "kicked": the fixed point plus
        ``kick`` times the real part of the leading eigenvector of the relaxed Jacobian (scaled
        so that its largest relative entry, as in :func:`scaled_jacobian`, is 1): the linear
        regime from the first iteration.  "fixed_point": the fixed point itself; round-off is then
        all that seeds the modes, and (62)'s Newton in the scheme does no step while (62) holds
        to its tolerance (1e-11), so the iteration can sit there without showing any rate.
    iterations : int
        Sweeps to run (the stopping rule is off: tol 1e-300).
    kick : float, optional
        Size of the kick of start "kicked" (its largest relative entry, as in
        :func:`scaled_jacobian`), in (0, 0.1]; by default 1e-7 for a state that repels, 1e-2 for one
        that attracts.
    lo, hi : float
        The fit uses iterations whose residual is in (lo, hi): above the floor the scheme's
        tolerances leave (1e-11, (62)'s in the scheme), below the nonlinear range.  With start
        "kicked" the band is set from L, the residual per unit kick after one sweep (probed at
        1e-4): (2 kick L, 1e-3 L) for a state that repels, (lo, min(hi, kick L)) for one that
        attracts.
    skip : int
        Iterations left out at the start (the transient of the other modes).
    min_window : int

    Returns
    -------
    CrossCheck
    """
    if not isinstance(result, StabilityResult) or result.status != "converged":
        raise ValueError("result is not valid; allowed: a converged StabilityResult (it carries the fixed point)")
    tw = THETA.check("theta_w", theta_w)
    tv = tw if theta_v is None else THETA.check("theta_v", theta_v)
    if start not in STARTS:
        raise ValueError(f"start = {start!r} is not valid; allowed: {', '.join(map(repr, STARTS))}")
    Integer(1).check("iterations", iterations)
    if kick is not None:
        Interval(0.0, 0.1, hi_closed=True).check("kick", kick)
    Integer(0).check("skip", skip)
    Integer(2).check("min_window", min_window)
    if not (isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and 0 < lo < hi):
        raise ValueError(f"lo = {lo!r}, hi = {hi!r} are not valid; allowed: 0 < lo < hi")
    opt = result.options
    M = Model(Problem.from_scene(result.scene))
    n, w, nu, uw = result.n, result.w, result.nu, result.slip_velocity
    J = relaxed_jacobian(map_jacobian(M, result.eta, nu, w, uw, opt.printed, opt.fd_step), tw, tv)
    lam1, v1 = leading(J, vectors=True)
    predicted = abs(lam1)
    popt = PaperOptions(n=n, theta_w=tw, theta_v=tv, tol=1e-300, max_iter=iterations, height=result.height,
                        printed=opt.printed, tail_tol=opt.tail_tol)
    if start == "census":
        guess = result.census_profile
    elif start == "fixed_point":
        guess = result.profile()
    else:
        D = np.concatenate([np.full(n, float(np.max(w))), nu * (1.0 - nu / NU_M), [abs(uw)]])
        v = np.real(v1 * np.exp(-1j * np.angle(v1[np.argmax(np.abs(v1))])))
        v = v / np.max(np.abs(v / D))                  # largest relative entry 1

        def kicked(size):
            dw, dnu, duw = _unpack(size * v, n)
            w1 = w + dw
            nu1 = nu_z_from_phi(np.log(nu) - np.log(NU_M - nu) + dnu / (nu * (1.0 - nu / NU_M)))[0]
            u1 = integrate_u(M, result.eta, nu1, w1, uw + duw, opt.printed)     # the guess's u_w is its u(0)
            return Profile(result.eta, u1, nu1, w1)
        # the residual after one sweep is linear in the kick, L per unit (probed at 1e-4).  A state that
        # repels is kicked by 1e-7 and fitted while the kick is below 1e-3 (residual below 1e-3 L: growth
        # stays clean below the scheme's floor, each sweep moving the state by more than the floor); one
        # that attracts is kicked by 1e-2 and fitted from below 1e-2 L down to lo
        probe = solve_paper(result.scene, replace(popt, max_iter=1), guess=kicked(1e-4))
        L = float(probe.history["residual"][0]) / 1e-4 if probe.history["residual"].size else math.nan
        grows = predicted >= 1.0
        if kick is None:
            kick = 1e-7 if grows else 1e-2
        if math.isfinite(L) and L > 0:
            if grows:
                lo, hi = 2.0 * kick * L, 1e-3 * L
            else:
                hi = max(min(hi, kick * L), 100.0 * lo)
        guess = kicked(kick)
    r = solve_paper(result.scene, popt, guess=guess)
    res = r.history["residual"]
    k = np.arange(1, res.size + 1)
    idx = np.nonzero((k > skip) & (res > lo) & (res < hi))[0]
    measured, window = math.nan, ()
    if idx.size:
        runs = np.split(idx, np.nonzero(np.diff(idx) > 1)[0] + 1)
        run = max(runs, key=len)
        if run.size >= min_window:
            slope = np.polyfit(k[run], np.log(res[run]), 1)[0]
            measured, window = float(math.exp(slope)), (int(k[run[0]]), int(k[run[-1]]))
    if r.nu.size == nu.size and r.height == result.height:
        dist = float(max(np.max(np.abs(r.w - w)) / np.max(w), np.max(np.abs(r.nu - nu)) / np.max(nu)))
    else:
        dist = math.nan
    return CrossCheck(theta_w=tw, theta_v=tv, start=start, predicted=predicted, measured=measured, window=window,
                      relative_error=measured / predicted - 1.0 if math.isfinite(measured) else math.nan,
                      status=r.status, iterations=r.iterations, residual=res, distance_to_fixed_point=dist)


__all__ = ["FIELDS", "PARTS", "STARTS", "STATUSES", "CrossCheck", "FixedPoint", "MapJacobian", "SchemeStabilityOptions",
           "StabilityResult", "cross_check", "fixed_point", "jacobi_jacobian", "map_jacobian", "relaxed_jacobian",
           "leading", "scaled_jacobian", "scheme_stability", "spectral_radius"]
