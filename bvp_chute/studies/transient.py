"""The model's own transient: method-of-lines time integration of the unsteady balances.

The unsteady, streamwise-uniform balances (1)-(3) with the laws (4)-(12) in the scalings (26), time in
(d/g)^(1/2), written in the mass coordinate m (``symbolic/unsteady.py``) and collocated on the
Chebyshev grid of :class:`bvp_chute.solve.unsteady.Columns`, are the differential-algebraic system

    B(y) y_t = F(y),   y = (nu_0..n, v_0..n, u_0..n, w_0..n),

B diagonal: 1 on the balances of nu, v, u, 2 w on that of w, and 0 on four algebraic rows: nu_0 = 0 at
the free surface (40)-(41), and at the wall v_n = 0 and the wall's slip and energy conditions ((49),
(50) for the bumpy wall, with the local stress ratio S/Pi where the steady conditions have
tan(alpha)).

How it is integrated, and why
-----------------------------
The algebraic unknowns are eliminated, and the remaining ODE for the 4 n differential unknowns
z = (nu_1..n, v_0..n-1, u_0..n-1, w_0..n-1) is integrated by scipy's Radau IIA (order 5, L-stable;
``method="BDF"`` is offered too):

* nu_0 = 0 and v_n = 0 are explicit;
* the wall's two conditions are solved for (u_n, w_n) by Newton at every evaluation (a 2 x 2 system:
  they depend on u_n and w_n through the local values and the D-derivatives at the wall node),
  warm-started from the last evaluation;
* the Jacobian of the reduced right-hand side is the generated analytic one with the algebraic
  unknowns eliminated by the implicit function theorem (the Schur complement
  J_dd - J_da J_aa^-1 J_ad, as in :meth:`Columns.reduced`), divided by the diagonal of B, plus the
  term from B's own dependence on w.

Why this and not an own implicit integrator on the full DAE: the elimination is exact and cheap (a
2 x 2 Newton per evaluation), after it the problem is a stiff ODE for which Radau IIA gives
error-controlled steps of order 5 and L-stability (the collocated diffusion has eigenvalues of order
n^4 / M^2, and the pressure waves of the normal balance oscillate: BDF of order above 2 is not
stable near the imaginary axis), so that no integrator of our own (whose error control would need
testing in its own right) is needed.  The steps are driven one at a time (``OdeSolver.step``), so
that every accepted step is checked before the next: nu must stay in (0, nu_m) at nodes 1..n and w > 0
everywhere, the wall's Newton must converge, and the step must not collapse; whichever fails ends the
run with that status, the reason and the time.  A result whose status is not ``"completed"`` (or a
requested ``"stopped"``) is not a transient to [0, t_end].

Mass is conserved by construction (the coordinate is Lagrangian: the holdup M is the grid's extent).
Momentum and energy are not enforced by the integrator; :meth:`Transient.momentum_budget` and
:meth:`Transient.energy_budget` recompute them from the saved fields with the steady path's
coefficients (``Problem.coefficients_nu``), not the generated unsteady terms:

    d/dt int_0^M u dm = M sin(alpha) - S_w,                                          (2), x
    d/dt int_0^M (u^2/2 + v^2/2 + w^2) dm = sin(alpha) int u dm - cos(alpha) int v dm
                                           - u_w S_w + K_w - int F0 F2 w^3 dm  (+ the (54) surplus),

the second from (2) and (3) with k = w^2 d g the fluctuation energy per unit mass (26) and the
dissipation (4)/(32) per unit mass F0 F2 w^3; the fluxes vanish at the free surface (nu = 0).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import BDF, Radau
from scipy.optimize import brentq

from .._generated import unsteady as gen_u
from ..model import NU_M
from ..solve.problem import Problem
from ..solve.unsteady import Columns

#: the statuses of a Transient: completed (reached t_end), stopped (the caller's stop test said so),
#: left_domain (nu left (0, nu_m) or w <= 0), failed (the integrator or the wall's Newton gave up),
#: budget (the wall-clock budget ran out)
STATUSES = ("completed", "stopped", "left_domain", "failed", "budget")
#: the nu level of the reported height H
H_NU = 1e-2
METHODS = {"Radau": Radau, "BDF": BDF}


# ---------------------------------------------------------------------------------------------
# quadrature and interpolation on the Chebyshev-Gauss-Lobatto nodes
# ---------------------------------------------------------------------------------------------
def clenshaw_curtis(n: int, M: float) -> np.ndarray:
    """Clenshaw-Curtis weights on the nodes m_j = M (1 - cos(j pi/n))/2 (Trefethen, clencurt): exact
    for polynomials of degree n."""
    theta = np.pi * np.arange(n + 1) / n
    x = np.zeros(n + 1)
    v = np.ones(n - 1)
    inner = np.arange(1, n)
    if n % 2 == 0:
        x[0] = x[n] = 1.0 / (n ** 2 - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * theta[inner]) / (4 * k ** 2 - 1)
        v -= np.cos(n * theta[inner]) / (n ** 2 - 1)
    else:
        x[0] = x[n] = 1.0 / n ** 2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * theta[inner]) / (4 * k ** 2 - 1)
    x[inner] = 2.0 * v / n
    return x * M / 2.0


def interpolate(nodes: np.ndarray, values: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The Chebyshev interpolant through ``values`` on the Lobatto ``nodes`` at ``at`` (barycentric
    formula of the second kind, weights (-1)^j halved at the ends)."""
    n = nodes.size - 1
    lam = (-1.0) ** np.arange(n + 1)
    lam[0] *= 0.5
    lam[-1] *= 0.5
    at = np.atleast_1d(np.asarray(at, dtype=float))
    diff = at[:, None] - nodes[None, :]
    hit = diff == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        c = lam / diff
        out = (c @ values) / c.sum(axis=1)
    rows, cols = np.nonzero(hit)
    out[rows] = values[cols]
    return out


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def height(m: np.ndarray, nu: np.ndarray, nu_s: float = H_NU) -> float:
    """H(nu_s): the height eta(m*) = int_m*^M dm/nu of the level m* where nu last falls to nu_s going up
    from the wall (the steady solution's ``crossing_height``, in the mass coordinate), by Gauss-Legendre
    on the Chebyshev interpolant of nu between the nodes; NaN if nu never reaches nu_s."""
    above = np.nonzero(nu >= nu_s)[0]
    if above.size == 0 or above[0] == 0:
        return math.nan
    i = int(above[0])
    f = lambda x: float(interpolate(m, nu, np.array([x]))[0]) - nu_s      # noqa: E731
    m_star = brentq(f, m[i - 1], m[i], xtol=1e-15 * m[-1]) if f(m[i - 1]) < 0 else m[i - 1]
    edges = np.concatenate([[m_star], m[i:]])
    a, b = edges[:-1], edges[1:]
    pts = ((a + b)[:, None] + (b - a)[:, None] * _GL_X[None, :]) / 2.0
    wts = (b - a)[:, None] * _GL_W[None, :] / 2.0
    vals = interpolate(m, nu, pts.ravel()).reshape(pts.shape)
    return float(np.sum(wts / vals))


# ---------------------------------------------------------------------------------------------
# the reduced ODE
# ---------------------------------------------------------------------------------------------
class WallFailure(RuntimeError):
    """The wall's two conditions could not be solved for (u_n, w_n)."""


class Reduced:
    """The DAE B(y) y_t = F(y) of ``cols`` with its algebraic unknowns eliminated (module docstring).

    ``full(z)`` is the consistent y (nu_0 = 0, v_n = 0, (u_n, w_n) from the wall's Newton), ``rhs(t, z)``
    = F_d / b_d and ``jac(t, z)`` its Jacobian (analytic, the Schur complement of the algebraic block).
    """

    def __init__(self, cols: Columns):
        self.cols = cols
        n, k = cols.n, cols.n + 1
        self.n, self.k = n, k
        self.d = cols.differential
        self.a = cols.algebraic
        self.iu, self.iw = 2 * k + n, 3 * k + n
        self._wall = getattr(gen_u, f"wall_{cols.P.scene.wall}")
        self._guess = None                  # (u_n, w_n) of the last solve
        self._cache = (None, None)
        self.evaluations = 0
        self.wall_iterations = 0

    def full(self, z) -> np.ndarray:
        """The consistent full state of the differential unknowns ``z``."""
        z = np.asarray(z, dtype=float)
        key, y = self._cache
        if key is not None and key.shape == z.shape and np.array_equal(key, z):
            return y
        y = np.zeros(self.cols.size)
        y[self.d] = z
        y[0] = 0.0
        y[self.k + self.n] = 0.0
        neighbour = (y[self.iu - 1], y[self.iw - 1])
        if self._guess is None:
            self._guess = neighbour
        try:
            un, wn = self._solve_wall(y, *self._guess)
        except WallFailure:
            # the warm start may come from a rejected trial stage far away: start again from the
            # values next to the wall before giving up
            un, wn = self._solve_wall(y, *neighbour)
        y[self.iu], y[self.iw] = un, wn
        self._guess = (un, wn)
        self._cache = (z.copy(), y)
        return y

    def _solve_wall(self, y, un, wn):
        """Newton on the wall's (slip, energy) conditions for (u_n, w_n), the other unknowns fixed."""
        P, D, n = self.cols.P, self.cols.D, self.n
        nu, v, u, w = self.cols.split(y)
        if not 0.0 < nu[n] < NU_M:
            raise WallFailure(f"nu = {nu[n]:.6g} at the wall is outside (0, nu_m = {NU_M})")
        nun = np.float64(nu[n])
        dnu, dv = float(D[n] @ nu), float(D[n] @ v)
        du0, dw0 = float(D[n, :n] @ u[:n]), float(D[n, :n] @ w[:n])
        Dnn = float(D[n, n])
        if not (np.isfinite(un) and np.isfinite(wn) and wn > 0):
            un, wn = float(u[n - 1]), float(max(w[n - 1], 1e-8))
        for it in range(40):
            du, dw = du0 + Dnn * un, dw0 + Dnn * wn
            with np.errstate(all="ignore"):
                T, J = gen_u.terms(nun, np.float64(wn), dnu, dv, du, dw, P.p, P.closure)
                r, Jw = self._wall(np.float64(un), nun, np.float64(wn), T[1], T[0], T[2], P.p, P.k, P.closure)
            r = np.asarray(r, dtype=float)
            # d(Pi, S, K)/d u_n (through u_m) and d/d w_n (through w and w_m)
            dflux_u = J[:3, 4] * Dnn
            dflux_w = J[:3, 1] + J[:3, 5] * Dnn
            A = np.empty((2, 2))
            A[:, 0] = Jw[:, 0] + Jw[:, 4] * dflux_u[0] + Jw[:, 3] * dflux_u[1] + Jw[:, 5] * dflux_u[2]
            A[:, 1] = Jw[:, 2] + Jw[:, 4] * dflux_w[0] + Jw[:, 3] * dflux_w[1] + Jw[:, 5] * dflux_w[2]
            if not (np.all(np.isfinite(A)) and np.all(np.isfinite(r))):
                raise WallFailure(f"the wall conditions are not finite at u_n = {un:.6g}, w_n = {wn:.6g}")
            try:
                step = np.linalg.solve(A, -r)
            except np.linalg.LinAlgError as exc:
                raise WallFailure(f"singular wall Jacobian at u_n = {un:.6g}, w_n = {wn:.6g}: {exc}") from None
            lam = 1.0
            while wn + lam * step[1] <= 0.0 and lam > 1e-6:
                lam *= 0.5
            un, wn = un + lam * step[0], wn + lam * step[1]
            self.wall_iterations += 1
            if abs(step[0]) <= 1e-14 * (1.0 + abs(un)) and abs(step[1]) <= 1e-14 * wn:
                return un, wn
            if it > 4 and abs(step[0]) <= 1e-12 * (1.0 + abs(un)) and abs(step[1]) <= 1e-12 * wn:
                return un, wn                # round-off of the conditions
        raise WallFailure(f"Newton on the wall conditions did not converge in 40 steps (u_n = {un:.6g}, "
                          f"w_n = {wn:.6g}, last step {step[0]:.2e}, {step[1]:.2e})")

    def rhs(self, t, z):
        self.evaluations += 1
        try:
            y = self.full(z)
        except WallFailure:
            return np.full(z.shape, np.nan)
        F = self.cols.residual(y)
        return F[self.d] / self.cols.mass(y)[self.d]

    def jac(self, t, z):
        y = self.full(z)
        F, J = self.cols.residual(y, jacobian=True)
        d, a = self.d, self.a
        X = np.linalg.solve(J[np.ix_(a, a)], J[np.ix_(a, d)])
        b = self.cols.mass(y)[d]
        Jr = (J[np.ix_(d, d)] - J[np.ix_(d, a)] @ X) / b[:, None]
        # B's own dependence on w: d(F_j / (2 w_j))/d w_j = ... - F_j / (2 w_j^2)
        wrows = np.nonzero(d >= 3 * self.k)[0]
        Jr[wrows, wrows] -= F[d[wrows]] / (b[wrows] * y[d[wrows]])
        return Jr


# ---------------------------------------------------------------------------------------------
# the result
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Transient:
    """A time integration of the unsteady balances (:func:`integrate`).

    Attributes
    ----------
    status, message : str
        One of :data:`STATUSES` and why (with the time); only ``"completed"`` (or the caller's
        ``"stopped"``) is a transient over the whole requested span.
    t : ndarray
        The saved times, in (d/g)^(1/2).
    y : ndarray
        (len(t), 4 (n + 1)): the full state at each saved time (nu, v, u, w on the nodes, the
        algebraic unknowns consistent).
    m : ndarray
        The nodes, m = 0 the free surface .. M the wall.
    mean_velocity : ndarray
        (1/M) int u dm: the flow rate per unit width over the holdup, (dg)^(1/2); what the DEM's
        centre-of-mass velocity is.
    surface_velocity, slip_velocity : ndarray
        u at m = 0 and at the wall.
    height : ndarray
        H(1e-2) = int_m*^M dm/nu, m* where nu last falls to 1e-2 going up (NaN where it does not).
    mean_energy, fluctuation_energy, kinetic_energy : ndarray
        (1/M) int (u^2 + v^2)/2 dm, (1/M) int w^2 dm (k = w^2 dg the fluctuation energy per unit mass,
        (26); k = 3T/2) and their sum: the kinetic energy per unit mass, in dg (the DEM's ke per
        sphere, mass 1).
    wall_shear : ndarray
        S at the wall, rho_0 d g.
    t_end : float
        The time asked for.
    stats : dict
        Steps, evaluations, Jacobians, LU decompositions, wall Newton iterations, wall-clock seconds.
    """

    status: str
    message: str
    t: np.ndarray
    y: np.ndarray
    m: np.ndarray
    mean_velocity: np.ndarray
    surface_velocity: np.ndarray
    slip_velocity: np.ndarray
    height: np.ndarray
    mean_energy: np.ndarray
    fluctuation_energy: np.ndarray
    kinetic_energy: np.ndarray
    wall_shear: np.ndarray
    t_end: float
    columns: Columns = field(repr=False)
    stats: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Whether the run covers its span: status completed or stopped (by the caller's test)."""
        return self.status in ("completed", "stopped")

    def fields(self, i: int) -> dict:
        """m and nu, v, u, w at saved time index ``i``."""
        nu, v, u, w = self.columns.split(self.y[i])
        return dict(t=float(self.t[i]), m=self.m, nu=nu, v=v, u=u, w=w)

    def deviation(self, y_ref, scale=None) -> np.ndarray:
        """max_j |y_j(t) - y_ref_j| / scale_j over the differential unknowns at every saved time (scale:
        each field's largest |value| in y_ref unless given)."""
        return deviation(self.columns, self.y, y_ref, scale)

    # -- budgets, recomputed from the fields --------------------------------------------------------
    def momentum_budget(self) -> dict:
        """The streamwise momentum balance (2) integrated over the column and in time.

        Returns t, ``momentum`` p(t) = int u dm (Clenshaw-Curtis), ``supply`` M sin(alpha) - S_w(t) with
        S_w = -F1 f w nu u_m at the wall from ``Problem.coefficients_nu`` (not the generated unsteady
        terms), ``supplied`` its time integral from t[0] (cumulative Simpson on the saved times), and
        ``defect`` = max |p - p(0) - supplied| / max(max |p - p(0)|, M sin(alpha) (t - t0)) (relative)."""
        from scipy.integrate import cumulative_simpson
        c = self.columns
        P = c.P
        sin_a = P.tan_a * P.cos_a
        wq = clenshaw_curtis(c.n, c.M)
        p = self.y[:, 2 * (c.n + 1):3 * (c.n + 1)] @ wq
        Sw = np.array([_wall_fluxes(c, yy)[0] for yy in self.y])
        supply = c.M * sin_a - Sw
        supplied = cumulative_simpson(supply, x=self.t, initial=0.0)
        scale = max(float(np.max(np.abs(p - p[0]))), c.M * sin_a * float(self.t[-1] - self.t[0]), 1e-300)
        return dict(t=self.t, momentum=p, supply=supply, supplied=supplied, wall_shear=Sw,
                    defect=float(np.max(np.abs(p - p[0] - supplied)) / scale))

    def energy_budget(self) -> dict:
        """The balance of mean plus fluctuation kinetic energy, (2) and (3) integrated over the column
        (module docstring), from the saved fields with the steady path's coefficients.

        Returns t, ``energy`` E(t) = int (u^2/2 + v^2/2 + w^2) dm, the terms of its rate (``gravity``
        sin(alpha) int u dm - cos(alpha) int v dm, ``wall`` K_w - u_w S_w, ``dissipation`` int F0 F2 w^3
        dm, ``surplus`` the production (38) minus the work of S where (54)'s shear rate makes them
        differ), ``supplied`` the time integral of the rate, and the relative ``defect`` as in
        :meth:`momentum_budget`."""
        from scipy.integrate import cumulative_simpson
        c = self.columns
        P = c.P
        sin_a, cos_a = P.tan_a * P.cos_a, P.cos_a
        wq = clenshaw_curtis(c.n, c.M)
        E, grav, wall, diss, surplus = (np.empty(self.t.size) for _ in range(5))
        for i, yy in enumerate(self.y):
            nu, v, u, w = c.split(yy)
            E[i] = wq @ (0.5 * u ** 2 + 0.5 * v ** 2 + w ** 2)
            grav[i] = sin_a * (wq @ u) - cos_a * (wq @ v)
            Sw, Kw = _wall_fluxes(c, yy)
            wall[i] = Kw - u[-1] * Sw
            co = P.coefficients_nu(nu)
            diss[i] = wq @ (co["F0"] * co["F2"] * w ** 3)
            f = P.shear_factor(co)
            surplus[i] = wq @ (co["F1"] * f * (f - 1.0) * w * nu * (c.D @ u) ** 2)
        rate = grav + wall - diss + surplus
        supplied = cumulative_simpson(rate, x=self.t, initial=0.0)
        scale = max(float(np.max(np.abs(E - E[0]))), float(np.max(np.abs(supplied))), 1e-300)
        return dict(t=self.t, energy=E, gravity=grav, wall=wall, dissipation=diss, surplus=surplus, rate=rate,
                    supplied=supplied, defect=float(np.max(np.abs(E - E[0] - supplied)) / scale))

    def summary(self, every: int = 1) -> dict:
        """JSON-ready: status, message, stats and the scalar series (every ``every``-th saved time)."""
        def arr(a):
            return [None if not math.isfinite(x) else float(x) for x in np.asarray(a)[::every]]
        return dict(status=self.status, message=self.message, t_end=self.t_end, n=self.columns.n,
                    holdup=self.columns.M, stats=self.stats, t=arr(self.t), mean_velocity=arr(self.mean_velocity),
                    surface_velocity=arr(self.surface_velocity), slip_velocity=arr(self.slip_velocity),
                    height=arr(self.height), kinetic_energy=arr(self.kinetic_energy),
                    mean_energy=arr(self.mean_energy), fluctuation_energy=arr(self.fluctuation_energy))


def _wall_fluxes(c: Columns, y) -> tuple:
    """(S, K) at the wall from ``Problem.coefficients_nu`` and D-derivatives: S = -F1 f w nu u_m,
    K = k3 w^2 nu w_m - cg_flux (nu k_cg) w^3 nu nu_m (the mass-coordinate forms of (31) and (11))."""
    nu, v, u, w = c.split(y)
    P = c.P
    co = P.coefficients_nu(nu[-1:])
    f = P.shear_factor(co)
    n = c.n
    um, wm, num = c.D[n] @ u, c.D[n] @ w, c.D[n] @ nu
    S = -co["F1"][0] * f[0] * w[n] * nu[n] * um
    K = co["k3"][0] * w[n] ** 2 * nu[n] * wm - P.params.cg_flux * nu[n] * co["k_cg"][0] * w[n] ** 3 * nu[n] * num
    return float(S), float(K)


def deviation(cols: Columns, Y, y_ref, scale=None) -> np.ndarray:
    """max over the differential unknowns of |y - y_ref| / scale, for each row of ``Y``; scale per field
    (nu, v, u, w) is the field's largest |value| in ``y_ref`` (1 for v, which a steady state has 0)."""
    Y = np.atleast_2d(Y)
    y_ref = np.asarray(y_ref, dtype=float)
    if scale is None:
        scale = field_scale(cols, y_ref)
    d = cols.differential
    return np.max(np.abs(Y[:, d] - y_ref[d]) / scale[d], axis=1)


def field_scale(cols: Columns, y) -> np.ndarray:
    """Per unknown, its field's largest |value| in ``y`` (v: at least 1 (dg)^(1/2))."""
    k = cols.n + 1
    s = np.empty(cols.size)
    for i in range(4):
        blk = np.abs(y[i * k:(i + 1) * k])
        s[i * k:(i + 1) * k] = max(float(blk.max()), 1.0 if i == 1 else 1e-300)
    return s


def scalars(cols: Columns, Y) -> dict:
    """The scalars of :class:`Transient` at every row of ``Y``."""
    wq = clenshaw_curtis(cols.n, cols.M)
    k = cols.n + 1
    Y = np.atleast_2d(Y)
    nu, v, u, w = Y[:, :k], Y[:, k:2 * k], Y[:, 2 * k:3 * k], Y[:, 3 * k:]
    mean_e = (0.5 * (u ** 2 + v ** 2)) @ wq / cols.M
    fluct = (w ** 2) @ wq / cols.M
    return dict(mean_velocity=u @ wq / cols.M, surface_velocity=u[:, 0].copy(), slip_velocity=u[:, -1].copy(),
                height=np.array([height(cols.m, row) for row in nu]), mean_energy=mean_e,
                fluctuation_energy=fluct, kinetic_energy=mean_e + fluct,
                wall_shear=np.array([_wall_fluxes(cols, yy)[0] for yy in Y]))


# ---------------------------------------------------------------------------------------------
# starts and stop tests
# ---------------------------------------------------------------------------------------------
def rest_start(cols: Columns, nu0: float, w0: float, surface_mass: float) -> np.ndarray:
    """Material at rest (u = v = 0) with uniform nu = nu0 and uniform w = w0: nu(m) = nu0 tanh(m / m_s),
    the free surface's jump to nu = 0 spread over the top ``surface_mass`` m_s of the column (the
    Chebyshev grid cannot carry a jump; the DEM's top layer is not sharp either)."""
    for name, val, ok, rng in (("nu0", nu0, 0 < nu0 < NU_M, f"(0, nu_m = {NU_M})"), ("w0", w0, w0 > 0, "> 0"),
                               ("surface_mass", surface_mass, 0 < surface_mass < cols.M, f"(0, M = {cols.M:g})")):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and ok):
            raise ValueError(f"{name} = {val!r} is not valid; allowed: {rng}")
    k = cols.n + 1
    nu = nu0 * np.tanh(cols.m / surface_mass)
    return np.concatenate([nu, np.zeros(k), np.zeros(k), np.full(k, float(w0))])


class ComingToRest:
    """A stop test for :func:`integrate`: the bed is coming to rest.  The mean velocity has fallen below
    ``fraction`` of the largest it has had, and nu has reached nu_m (1 - ``gap``) somewhere.

    At rest the model's balances degenerate (w -> 0, and nu -> nu_m so that G(nu) w^2 = m cos(alpha) can
    hold: no fluctuation energy, no pressure but from packing), so an integration that approaches a static
    bed cannot reach it (the wall's conditions lose their root w_n > 0, or the step size collapses); this
    test names the approach before that happens."""

    def __init__(self, cols: Columns, fraction: float = 0.1, gap: float = 1e-3):
        for name, val in (("fraction", fraction), ("gap", gap)):
            if not (isinstance(val, (int, float)) and 0 < val < 1):
                raise ValueError(f"{name} = {val!r} is not valid; allowed: a number in (0, 1)")
        self.cols, self.fraction, self.gap = cols, float(fraction), float(gap)
        self.wq = clenshaw_curtis(cols.n, cols.M)
        self.u_max = 0.0

    def __call__(self, t, y):
        nu, v, u, w = self.cols.split(y)
        U = float(self.wq @ u) / self.cols.M
        self.u_max = max(self.u_max, U)
        if self.u_max > 0 and U < self.fraction * self.u_max and np.max(nu) >= NU_M * (1 - self.gap):
            return (f"coming to rest: mean velocity {U:.4g} < {self.fraction:g} x its largest {self.u_max:.4g}, "
                    f"max nu = {np.max(nu):.6f} (nu_m = {NU_M}), max w = {np.max(w):.3g}")
        return None


def leading_mode(cols: Columns, y_steady) -> tuple:
    """(s, q): the eigenvalue of largest real part of the linearised dynamics about the steady state
    ``y_steady`` (``Columns.reduced``: d(dy_d)/dt = A dy_d, eigenpairs by ``scipy.linalg.eig``) and its
    eigenvector lifted to the full state by E, real (the leading eigenvalue must be real), scaled so that
    its largest component relative to :func:`field_scale` is 1 in size, and oriented so that it raises
    the mean velocity (int q_u dm > 0): +q is the faster side, -q the slower."""
    from scipy.linalg import eig
    A, E = cols.reduced(y_steady)
    ev, V = eig(A)
    i = int(np.argmax(ev.real))
    s = ev[i]
    if abs(s.imag) > 1e-9 * max(abs(s.real), 1e-300):
        raise ValueError(f"the leading eigenvalue {s} is not real: no single real mode to start from")
    q = (E @ V[:, i]).real
    sc = field_scale(cols, y_steady)
    d = cols.differential
    q /= np.max(np.abs(q[d]) / sc[d])
    k = cols.n + 1
    if clenshaw_curtis(cols.n, cols.M) @ q[2 * k:3 * k] < 0:
        q = -q
    return float(s.real), q


def fit_rate(t, dev, t0: float, t1: float) -> dict:
    """The exponential rate of ``dev`` over [t0, t1]: the slope of a least-squares line through
    log(dev), and how far log(dev) strays from it (``straightness``: the largest residual)."""
    t, dev = np.asarray(t, dtype=float), np.asarray(dev, dtype=float)
    sel = (t >= t0) & (t <= t1) & (dev > 0)
    if sel.sum() < 3:
        raise ValueError(f"the window [{t0:g}, {t1:g}] holds {int(sel.sum())} saved times; allowed: at least 3")
    L = np.log(dev[sel])
    c = np.polyfit(t[sel], L, 1)
    return dict(rate=float(c[0]), straightness=float(np.max(np.abs(L - np.polyval(c, t[sel])))),
                points=int(sel.sum()), t0=float(t0), t1=float(t1))


# ---------------------------------------------------------------------------------------------
# the integration
# ---------------------------------------------------------------------------------------------
def _check_state(cols: Columns, y, what: str):
    """The reason ``y`` is outside the model's domain (nu in (0, nu_m) at nodes 1..n, w > 0), or ''."""
    nu, v, u, w = cols.split(y)
    if not np.all(np.isfinite(y)):
        bad = int(np.nonzero(~np.isfinite(y))[0][0])
        return f"{what}: a field is not finite (unknown {bad})"
    j = int(np.argmin(nu[1:])) + 1
    if nu[j] <= 0.0:
        return f"{what}: nu = {nu[j]:.6g} at node {j} (m = {cols.m[j]:.6g}) left (0, nu_m = {NU_M})"
    j = int(np.argmax(nu))
    if nu[j] >= NU_M:
        return f"{what}: nu = {nu[j]:.6g} at node {j} (m = {cols.m[j]:.6g}) left (0, nu_m = {NU_M})"
    j = int(np.argmin(w))
    if w[j] <= 0.0:
        return f"{what}: w = {w[j]:.6g} at node {j} (m = {cols.m[j]:.6g}) is not > 0"
    return ""


def integrate(scene, y0, t_end: float, *, n: int | None = None, holdup: float | None = None, t_save=None,
              rtol: float = 1e-8, atol=None, method: str = "Radau", max_step: float = math.inf,
              first_step: float | None = None, stop=None, wall_clock: float = math.inf,
              columns: Columns | None = None) -> Transient:
    """Integrate B(y) y_t = F(y), the collocated balances (1)-(3) in the mass coordinate, from ``y0``.

    Parameters
    ----------
    scene : Scene
        The scene (its wall must fix the slip: bumpy or johnson_jackson).
    y0 : array_like
        The initial state on the Chebyshev nodes, (nu_0..n, v_0..n, u_0..n, w_0..n), node 0 the free
        surface.  nu must lie in (0, nu_m) at nodes 1..n and w > 0; nu_0 and v_n are set to 0 and
        (u_n, w_n) to the solution of the wall's conditions (a consistent start).
    t_end : float
        The end time, in (d/g)^(1/2), > 0.
    n : int, optional
        Chebyshev degree; by default from the length of ``y0`` (4 (n + 1)).
    holdup : float, optional
        M; the scene's holdup by default.
    t_save : None, int or array_like
        None: every accepted step is saved; an int N: N + 1 equally spaced times on [0, t_end]; an
        array: those times (in [0, t_end], increasing), from the integrator's dense output.
    rtol, atol : float
        The integrator's tolerances; atol by default rtol times each field's largest |value| in y0
        (1 for v and u where they are 0).
    method : {"Radau", "BDF"}
    max_step, first_step : float
        Passed to the integrator.
    stop : callable, optional
        stop(t, y) -> str or None, called after every accepted step with the full state; a string ends
        the run with status ``"stopped"`` and that reason.
    wall_clock : float
        Seconds of computing after which the run ends with status ``"budget"``.
    columns : Columns, optional
        A ready collocation of the scene at this holdup and n (saves rebuilding it).

    Returns
    -------
    Transient
        With the status and its reason; the fields and scalars at the saved times up to where it ended.
    """
    if not (isinstance(t_end, (int, float, np.floating, np.integer)) and math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} is not valid; allowed: a finite number > 0")
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not valid; allowed: {', '.join(METHODS)}")
    if not (isinstance(rtol, (int, float)) and 1e-13 <= rtol <= 1e-2):
        raise ValueError(f"rtol = {rtol!r} is not valid; allowed: a number in [1e-13, 1e-2]")
    y0 = np.array(y0, dtype=float)
    if y0.ndim != 1 or y0.size % 4 or y0.size < 36:
        raise ValueError(f"y0 has shape {y0.shape}; allowed: a vector of 4 (n + 1) values, n >= 8")
    n_y0 = y0.size // 4 - 1
    if n is None:
        n = n_y0
    if n != n_y0:
        raise ValueError(f"y0 has {y0.size} values = 4 (n + 1) with n = {n_y0}, not n = {n}")
    cols = columns
    if cols is None:
        cols = Columns(Problem.from_scene(scene, holdup), n)
    elif cols.n != n or (holdup is not None and cols.M != holdup):
        raise ValueError(f"columns has n = {cols.n}, M = {cols.M}; asked n = {n}, holdup = {holdup}")
    k = n + 1
    y0[0] = 0.0
    y0[k + n] = 0.0
    why = _check_state(cols, y0, "y0")
    if why:
        raise ValueError(why + "; allowed: nu in (0, nu_m) at nodes 1..n, w > 0 at every node")
    if t_save is None:
        saves = None
    elif isinstance(t_save, (int, np.integer)) and not isinstance(t_save, bool):
        if t_save < 1:
            raise ValueError(f"t_save = {t_save!r} is not valid; allowed: None, an int >= 1 or increasing times")
        saves = np.linspace(0.0, float(t_end), int(t_save) + 1)
    else:
        saves = np.asarray(t_save, dtype=float)
        if saves.ndim != 1 or saves.size < 1 or np.any(np.diff(saves) <= 0) or saves[0] < 0 or saves[-1] > t_end:
            raise ValueError(f"t_save = {t_save!r} is not valid; allowed: increasing times in [0, t_end = {t_end}]")
    red = Reduced(cols)
    red._guess = (y0[red.iu], y0[red.iw]) if y0[red.iw] > 0 else None
    z0 = y0[cols.differential]
    try:
        yc = red.full(z0)
    except WallFailure as exc:
        raise ValueError(f"y0: the wall conditions cannot be met: {exc}") from None
    why = _check_state(cols, yc, "y0 with the wall's (u_n, w_n)")
    if why:
        raise ValueError(why)
    if atol is None:
        sc = field_scale(cols, yc)
        k_ = cols.n + 1
        sc[2 * k_:3 * k_] = np.maximum(sc[2 * k_:3 * k_], 1.0)
        atol = rtol * sc[cols.differential]
    start = time.perf_counter()
    solver = METHODS[method](red.rhs, 0.0, z0, float(t_end), rtol=rtol, atol=atol, jac=red.jac,
                             max_step=max_step, first_step=first_step)
    T, Y = [], []
    if saves is None:
        T.append(0.0)
        Y.append(yc.copy())
        nxt = 0
    else:
        nxt = 0
        if saves[0] == 0.0:
            T.append(0.0)
            Y.append(yc.copy())
            nxt = 1
    status, message = "completed", f"reached t_end = {t_end:g}"
    steps = 0
    while True:
        if solver.status != "running":
            break
        t_old = solver.t
        try:
            msg = solver.step()
        except WallFailure as exc:
            status, message = "failed", f"in the step from t = {t_old:.6g}: {exc}"
            break
        steps += 1
        if solver.status == "failed":
            status, message = "failed", f"the integrator failed after t = {t_old:.6g}: {msg}"
            break
        try:
            y = red.full(solver.y).copy()
        except WallFailure as exc:
            status, message = "failed", f"at t = {solver.t:.6g}: {exc}"
            break
        why = _check_state(cols, y, f"at t = {solver.t:.6g} (step from {t_old:.6g})")
        if why:
            status, message = "left_domain", why
            T.append(solver.t)
            Y.append(y)
            break
        if saves is None:
            T.append(solver.t)
            Y.append(y)
        else:
            dense = None
            while nxt < saves.size and saves[nxt] <= solver.t:
                if dense is None:
                    dense = solver.dense_output()
                T.append(float(saves[nxt]))
                Y.append(red.full(dense(saves[nxt])).copy())
                nxt += 1
        if stop is not None:
            reason = stop(solver.t, y)
            if reason:
                status, message = "stopped", f"at t = {solver.t:.6g}: {reason}"
                if saves is not None and (not T or T[-1] != solver.t):
                    T.append(solver.t)
                    Y.append(y)
                break
        if time.perf_counter() - start > wall_clock:
            status, message = "budget", f"the wall-clock budget of {wall_clock:g} s ran out at t = {solver.t:.6g}"
            break
    Y = np.array(Y) if Y else np.empty((0, cols.size))
    T = np.array(T)
    sc = scalars(cols, Y) if Y.size else {name: np.empty(0) for name in (
        "mean_velocity", "surface_velocity", "slip_velocity", "height", "mean_energy", "fluctuation_energy",
        "kinetic_energy", "wall_shear")}
    stats = dict(steps=steps, evaluations=red.evaluations, jacobians=int(solver.njev), lu=int(solver.nlu),
                 wall_newton=red.wall_iterations, seconds=time.perf_counter() - start, method=method, rtol=rtol)
    return Transient(status=status, message=message, t=T, y=Y, m=cols.m, t_end=float(t_end), columns=cols,
                     stats=stats, **sc)


__all__ = ["ComingToRest", "H_NU", "METHODS", "STATUSES", "Reduced", "Transient", "WallFailure", "clenshaw_curtis",
           "deviation", "field_scale", "fit_rate", "height", "integrate", "interpolate", "leading_mode", "rest_start",
           "scalars"]
