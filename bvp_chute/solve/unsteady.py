"""The model's unsteady balances on a Chebyshev grid in the mass coordinate (method of lines).

The balances of ``symbolic/unsteady.py`` (generated: ``bvp_chute._generated.unsteady``) for the fields
nu, v (normal velocity), u, w of m in [0, M] (m the material above a point: 0 the free surface, M the
wall, the holdup) are collocated on the Chebyshev-Gauss-Lobatto points m_j = M (1 - cos(j pi/n))/2,
j = 0..n, which cluster at both ends.  Unknowns y = (nu_0..n, v_0..n, u_0..n, w_0..n); the rows are

* nu_t = nu^2 v_m at j >= 1; at the free surface (j = 0) the algebraic row nu_0 = 0 (Pi, S and K
  vanish there with nu, (40)-(41); the balances need no other surface condition: every
  m-derivative's coefficient carries nu);
* v_t = -cos(alpha) + (Pi)_m at j < n; at the wall v_n = 0;
* u_t = sin(alpha) - (S)_m at j < n; at the wall the slip condition of the scene's wall;
* 2 w w_t = src_e + (K)_m at j < n; at the wall the energy condition of the scene's wall,

with every flux evaluated at the nodes from the local values and the D-derivatives (D the Chebyshev
differentiation matrix) and differentiated by D again.  So B(y) y_t = F(y) with B diagonal (1 on the
rows of the balances for nu, v, u, 2 w on those for w, 0 on the four algebraic rows), and the
Jacobian dF/dy is assembled from the generated derivatives of the terms: analytic, no finite
differences.  A steady state is F(y) = 0 (Newton on the grid, from a census profile); the linearised
dynamics about it are B d(dy)/dt = J dy, the generalised eigenvalue problem J q = s B q.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._generated import unsteady as gen_u
from ..model import NU_M
from .problem import Problem

#: the four fields, in the order of the blocks of y
FIELDS = ("nu", "v", "u", "w")


def not_covered(wall: str) -> str:
    """Why the unsteady balances cannot take the wall ``wall`` ('' where they can): a wall that leaves the
    slip free fixes S/N at the wall instead of the slip, and its condition is not among the generated ones."""
    if wall in gen_u.WALLS:
        return ""
    return (f"wall = {wall!r} leaves the slip free (its momentum condition fixes S/N at the wall, not the slip): "
            f"the unsteady balances cover the walls {', '.join(gen_u.WALLS)}")


def chebyshev(n: int, M: float):
    """Chebyshev-Gauss-Lobatto points m_j = M (1 - cos(j pi/n))/2 on [0, M] and the differentiation
    matrix D (Trefethen, Spectral Methods in MATLAB, cheb), rows summing to zero exactly."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)                  # 1 .. -1
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    X = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (X + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    # m = M (1 - x)/2: d/dm = -(2/M) d/dx
    return M * (1.0 - x) / 2.0, -(2.0 / M) * D


class Columns:
    """The method-of-lines model of one scene at holdup M on n + 1 Chebyshev nodes.

    Parameters
    ----------
    problem : Problem
        The scene at its holdup (``Problem.from_scene(scene, holdup)``).
    n : int
        Chebyshev degree (n + 1 nodes).
    """

    def __init__(self, problem: Problem, n: int):
        if not (isinstance(n, (int, np.integer)) and 8 <= n <= 2000):
            raise ValueError(f"n = {n!r} is not valid; allowed: an integer in [8, 2000]")
        name = problem.scene.wall
        why = not_covered(name)
        if why:
            raise ValueError(why)
        self.P = problem
        self.n = int(n)
        self.M = problem.holdup
        self.m, self.D = chebyshev(self.n, self.M)
        self._wall = getattr(gen_u, f"wall_{name}")
        k = self.n + 1
        self.size = 4 * k
        #: the algebraic rows (and the unknowns they fix): nu at the surface, v, u, w at the wall
        self.algebraic = np.array([0, k + self.n, 2 * k + self.n, 3 * k + self.n])
        self.differential = np.setdiff1d(np.arange(self.size), self.algebraic)

    # -- pieces -------------------------------------------------------------------------------
    def split(self, y):
        k = self.n + 1
        return y[:k], y[k:2 * k], y[2 * k:3 * k], y[3 * k:]

    def _terms(self, y):
        nu, v, u, w = self.split(y)
        D = self.D
        with np.errstate(divide="ignore", invalid="ignore"):      # 1/nu of unused coefficients at nu = 0
            T, J = gen_u.terms(np.clip(nu, 0.0, NU_M * (1 - 1e-15)), w, D @ nu, D @ v, D @ u, D @ w,
                               self.P.p, self.P.closure)
        return T, J

    def mass(self, y):
        """The diagonal of B(y): 1 on the balances of nu, v, u; 2 w on that of w; 0 on the algebraic rows."""
        k = self.n + 1
        b = np.ones(self.size)
        b[3 * k:] = 2.0 * self.split(y)[3]
        b[self.algebraic] = 0.0
        return b

    def residual(self, y, jacobian: bool = False):
        """F(y) (and, with ``jacobian``, dF/dy, dense (4(n+1))^2)."""
        k, n, D = self.n + 1, self.n, self.D
        nu, v, u, w = self.split(y)
        T, J = self._terms(y)
        Pi, S, K, s_nu, s_v, s_u, s_e = T
        F = np.concatenate([s_nu, s_v + D @ Pi, s_u - D @ S, s_e + D @ K])
        r, Jw = self._wall(u[n], nu[n], w[n], S[n], Pi[n], K[n], self.P.p, self.P.k, self.P.closure)
        F[0] = nu[0]
        F[k + n] = v[n]
        F[2 * k + n] = r[0]
        F[3 * k + n] = r[1]
        if not jacobian:
            return F
        # d(term)/dy, (7, k, 4k): local values (nu, w) and gradients (D nu, D v, D u, D w)
        dT = np.zeros((7, k, self.size))
        blocks = {0: 0, 1: 3, 2: 0, 3: 1, 4: 2, 5: 3}       # VAR_NAMES -> the block it comes from
        for i in range(7):
            for j, blk in blocks.items():
                c = J[i, j]
                if not np.any(c):
                    continue
                sl = slice(blk * k, (blk + 1) * k)
                if j < 2:
                    dT[i, np.arange(k), blk * k + np.arange(k)] += c
                else:
                    dT[i, :, sl] += c[:, None] * D
        Jac = np.concatenate([dT[3], dT[4] + D @ dT[0], dT[5] - D @ dT[1], dT[6] + D @ dT[2]])
        Jac[0] = 0.0
        Jac[0, 0] = 1.0
        Jac[k + n] = 0.0
        Jac[k + n, k + n] = 1.0
        e = {0: 2 * k + n, 1: n, 2: 3 * k + n}              # u, nu, w at the wall
        for row, i in ((2 * k + n, 0), (3 * k + n, 1)):
            g = np.zeros(self.size)
            for j, idx in e.items():
                g[idx] += Jw[i, j]
            g += Jw[i, 3] * dT[1, n] + Jw[i, 4] * dT[0, n] + Jw[i, 5] * dT[2, n]
            Jac[row] = g
        return F, Jac

    # -- steady states and their spectra ------------------------------------------------------
    def scale(self, y):
        """Row scales of F for a convergence test: each balance over its largest source."""
        k = self.n + 1
        nu, v, u, w = self.split(y)
        T, _ = self._terms(y)
        s = np.ones(self.size)
        s[:k] = max(np.max(np.abs(nu)), 1e-300) ** 2 * max(np.max(np.abs(self.D @ v)), 1.0)
        s[k:2 * k] = self.P.cos_a
        s[2 * k:3 * k] = self.P.tan_a * self.P.cos_a
        s[3 * k:] = max(float(np.max(np.abs(T[6] - T[6].mean()) + np.abs(self.D @ T[2]))), 1e-300)
        return s

    def steady(self, y0, tol: float = 1e-11, max_iter: int = 40):
        """Newton on F(y) = 0 from ``y0``; returns :class:`Steady` (status and reason, never a fake state)."""
        y = np.array(y0, dtype=float)
        hist = []
        for it in range(max_iter):
            F, J = self.residual(y, jacobian=True)
            res = float(np.max(np.abs(F) / self.scale(y)))
            hist.append(res)
            if not np.isfinite(res):
                return Steady("failed", f"residual not finite at Newton step {it}", y, res, it, tuple(hist), self)
            if res < tol:
                return Steady("converged", f"scaled residual {res:.2e} < {tol:g} after {it} Newton steps", y, res, it,
                              tuple(hist), self)
            try:
                dy = np.linalg.solve(J, -F)
            except np.linalg.LinAlgError as exc:
                return Steady("failed", f"singular Jacobian at Newton step {it}: {exc}", y, res, it, tuple(hist), self)
            step = float(np.max(np.abs(dy) / (np.abs(y) + 1e-8)))
            if step < 1e-10 and res < 1e3 * tol:
                # the residual is at the round-off of D (which grows like n^2): the Newton step says so
                return Steady("converged", f"Newton step {step:.1e} relative, scaled residual {res:.2e} (round-off) "
                              f"after {it} steps", y, res, it, tuple(hist), self)
            lam = 1.0
            for _ in range(30):                     # keep w > 0 and 0 <= nu < nu_m
                yt = y + lam * dy
                nu_t, _, _, w_t = self.split(yt)
                if np.all(w_t > 0) and np.all(nu_t[1:] > 0) and np.all(nu_t < NU_M):
                    Ft = self.residual(yt)
                    if np.max(np.abs(Ft) / self.scale(yt)) < (1 - 0.1 * lam) * res or lam < 1e-3:
                        break
                lam *= 0.5
            y = yt
        return Steady("not_converged", f"scaled residual {hist[-1]:.2e} after {max_iter} Newton steps (tol {tol:g})",
                      y, hist[-1], max_iter, tuple(hist), self)

    def reduced(self, y):
        """The linearised dynamics on the differential unknowns: the algebraic rows eliminated
        (Schur complement), ``A`` with d(dy_d)/dt = A dy_d, and the map E from dy_d to the full dy."""
        _, J = self.residual(y, jacobian=True)
        d, a = self.differential, self.algebraic
        Jdd, Jda, Jad, Jaa = J[np.ix_(d, d)], J[np.ix_(d, a)], J[np.ix_(a, d)], J[np.ix_(a, a)]
        X = np.linalg.solve(Jaa, Jad)              # dy_a = -X dy_d
        b = self.mass(y)[d]
        A = (Jdd - Jda @ X) / b[:, None]
        E = np.zeros((self.size, d.size))
        E[d, np.arange(d.size)] = 1.0
        E[a] = -X
        return A, E


@dataclass(frozen=True)
class Steady:
    """A steady state on the Chebyshev grid (``Columns.steady``)."""

    status: str
    message: str
    y: np.ndarray
    residual: float
    iterations: int
    history: tuple
    columns: Columns

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    def fields(self) -> dict:
        """nu, v, u, w at the nodes (wall last) and m."""
        nu, v, u, w = self.columns.split(self.y)
        return dict(m=self.columns.m, nu=nu, v=v, u=u, w=w)

    def numbers(self) -> dict:
        """slip (u at the wall), surface velocity (u at m = 0), wall nu and w, and the height of the
        column where nu falls to 1e-2 (int dm/nu from the wall up to it, Clenshaw-Curtis on the nodes
        below it is not spectral: trapezoid on a fine interpolant)."""
        f = self.fields()
        return dict(slip_velocity=float(f["u"][-1]), surface_velocity=float(f["u"][0]), wall_nu=float(f["nu"][-1]),
                    wall_w=float(f["w"][-1]), max_nu=float(np.max(f["nu"])))


def initial_from_solution(cols: Columns, sol) -> np.ndarray:
    """A steady profile ``sol`` (a converged Solution, either formulation) on the nodes: m = N/cos(alpha)
    at each of its points; the overburden formulation's spline is evaluated at x = ln(M/m), the height
    formulation's nodes are interpolated in ln m (Newton on the grid converges from either); above the
    profile's top the isothermal dilute tail (w, u constant, G(nu) w^2 = m cos(alpha))."""
    P = cols.P
    pr = getattr(sol, "profiles", None)
    m = cols.m
    with np.errstate(divide="ignore"):
        x = np.log(cols.M / np.maximum(m, 1e-300))
    if pr is not None and pr.formulation == "overburden":
        from .solution import fields
        xt = float(pr.s[-1])
        st = fields(P, pr.states(np.minimum(x, xt)))
        nu, u, w = np.array(st["nu"]), np.array(st["u"]), np.array(st["w"])
    elif getattr(sol, "N", None) is not None and len(sol.N) > 1:
        xs = np.log(cols.M * P.cos_a / np.asarray(sol.N, dtype=float))     # increasing from the wall
        xt = float(xs[-1])
        nu, u, w = (np.interp(np.minimum(x, xt), xs, np.asarray(getattr(sol, k), dtype=float)) for k in ("nu", "u", "w"))
    else:
        raise ValueError("the profile must be a converged Solution (its profiles or its node fields)")
    top = x > xt
    F00 = float(P.coefficients_nu(np.array([0.0]))["F0"][0])
    nu[top] = m[top] * P.cos_a / (F00 * w[top] ** 2)
    nu[0] = 0.0
    v = np.zeros_like(nu)
    return np.concatenate([nu, v, u, w])


__all__ = ["Columns", "FIELDS", "Steady", "chebyshev", "initial_from_solution", "not_covered"]
del math
