"""The numeric problem of one scene at one holdup: parameters by name, closures, wall, system.

A ``Problem`` is what every solver shares.  It turns a :class:`~bvp_chute.model.Scene`
into the plain floats and arrays the generated functions take, binds the generated
system to the scene's closure, and evaluates the model's local quantities (coefficients,
w from (30)) and the wall conditions (49), (50) through the generated functions, so that
no module writes them again.
"""
from __future__ import annotations

import math
from dataclasses import astuple, dataclass, make_dataclass

import numpy as np

from .. import _generated as gen
from .._generated import coefficients as gen_coefficients
from .._generated import system as gen_system
from ..model import NU_M, Scene, closure_module, coefficient_dict, nu_z_from_phi
from ..model.wall import requirement, slip_determined, wall_module, wall_vector
from ..model.closures import BULK_PARAM_NAMES


def _params_class():
    """The parameters of the generated functions, by name, in the generated order (PARAM_NAMES)."""
    cls = make_dataclass("Params", [(n, float) for n in gen.PARAM_NAMES], frozen=True,
                         namespace={"vector": lambda self: np.array(astuple(self), dtype=float)})
    cls.__doc__ = ("The parameters of the generated functions, by name (fields: _generated.PARAM_NAMES); "
                   "``vector()`` is the array they take.")
    cls.__module__ = __name__
    return cls


Params = _params_class()


@dataclass(frozen=True, eq=False)
class Problem:
    """Scene-derived constants and functions for a fixed holdup.

    Attributes
    ----------
    scene : Scene
    holdup : float
        m = int nu d(eta), units of d.
    N0 : float
        Normal stress at the wall, N(0) = m cos(alpha) (from (27) integrated).
    wall : module
        The generated module of the scene's wall (``bvp_chute._generated.wall_<name>``).
    k : tuple
        The wall's constant vector (its CONSTANT_NAMES), as the wall functions take it.
    params : Params
    p : ndarray
        ``params.vector()``, as the generated functions take it (no wall constant is among them).
    closure : module
        The generated closure (chi) of the scene's model.  The generated system serves both
        flux options: ``params.cg_flux`` is 1 if the scene keeps the concentration-gradient
        flux of (11), else 0.  Likewise each switch between a derived and a printed form
        (``ModelOptions.forms``) is a parameter: ``f0_mu``, ``f3_nu``, ``f3_rounded``, ``q_sign``,
        ``shear_54`` (``ModelOptions.form_parameters``).
    """

    scene: Scene
    holdup: float
    N0: float
    wall: object
    k: tuple
    params: Params
    p: np.ndarray
    closure: object

    @classmethod
    def from_scene(cls, scene: Scene, holdup: float | None = None) -> "Problem":
        m = float(scene.holdup if holdup is None else holdup)
        if not m > 0:
            raise ValueError(f"holdup = {m!r} is not valid; allowed: holdup > 0")
        a = scene.alpha
        N0 = m * math.cos(a)
        prm = Params(tan_a=math.tan(a), cos_a=math.cos(a), N0=N0, r=scene.r, mu=scene.mu,
                     cg_flux=1.0 if scene.model.concentration_gradient_flux else 0.0,
                     **scene.model.form_parameters())
        return cls(scene=scene, holdup=m, N0=N0, wall=wall_module(scene.wall), k=wall_vector(scene), params=prm,
                   p=prm.vector(), closure=closure_module(scene.model.radial_distribution))

    def __reduce__(self):
        """Pickled as its scene and holdup (the generated modules are rebound on unpickling), so that
        Solutions travel to and from worker processes."""
        return (Problem.from_scene, (self.scene, self.holdup))

    # -- the generated system, bound to this problem -------------------------
    def generated(self, formulation: str):
        """(rhs, jac, bc, bc_jac) of ``formulation`` as generated: rhs and jac take (..., p, closure),
        the wall's bc and bc_jac (..., p, k, closure)."""
        return (getattr(gen_system, f"rhs_{formulation}"), getattr(gen_system, f"jac_{formulation}"),
                getattr(self.wall, f"bc_{formulation}"), getattr(self.wall, f"bc_jac_{formulation}"))

    def functions(self, formulation: str):
        """(rhs, jac, bc, bc_jac) of ``formulation`` with the parameters, the wall's constants and the
        closure bound."""
        p, k, c = self.p, self.k, self.closure
        rhs, jac, bc, bcj = self.generated(formulation)
        return (lambda x, y: rhs(x, y, p, c), lambda x, y: jac(x, y, p, c),
                lambda a, b: bc(a, b, p, k, c), lambda a, b: bcj(a, b, p, k, c))

    @property
    def wall_requirement(self) -> str:
        """Why the scene's wall cannot hold any steady state ('' where it can), before any work
        (``bvp_chute.model.wall.requirement``)."""
        return requirement(self.scene, self.p, self.k)

    @property
    def slip_determined(self) -> bool:
        """Whether the wall fixes the slip (False: it is 0 by convention, velocities relative to the wall)."""
        return slip_determined(self.scene.wall)

    # -- model evaluations ---------------------------------------------------
    @property
    def bulk(self) -> tuple:
        """The bulk form switches as the coefficient functions take them (``BULK_PARAM_NAMES``)."""
        return tuple(getattr(self.params, n) for n in BULK_PARAM_NAMES)

    def coefficients(self, phi):
        """(nu, z, dict of COEFFICIENT_NAMES) at phi = ln(nu/(nu_m - nu))."""
        nu, z = nu_z_from_phi(phi)
        return nu, z, coefficient_dict(nu, z, self.scene.r, self.scene.mu, self.closure, self.bulk)

    def values(self, phi):
        """(nu, z, dict of VALUE_NAMES) at phi: the coefficients without their nu-derivatives (cheaper
        than :meth:`coefficients`; equal to its values to round-off, chi coming from the closure's
        first-derivative function instead of its second)."""
        nu, z, v = gen_coefficients.values_at_phi(np.asarray(phi, dtype=float), self.p, self.closure)
        shape = np.shape(nu)
        return nu, z, {n: np.broadcast_to(x, shape) for n, x in zip(gen.VALUE_NAMES, v)}

    def coefficients_nu(self, nu):
        """dict of COEFFICIENT_NAMES at nu in [0, nu_m) (nu = 0 allowed: the dilute limits)."""
        nu = np.asarray(nu, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):       # 1/nu terms at nu = 0 are not used there
            return coefficient_dict(nu, 1.0 - nu / NU_M, self.scene.r, self.scene.mu, self.closure, self.bulk)

    def shear_factor(self, c):
        """The ratio of (38)'s shear rate to the model's du/deta, from the coefficients ``c``: 1 with
        ``shear_rate = "eq38"``, F0 with "eq54" ((54) drops F0).  S = F1 w du/deta times this is the
        shear stress (31) and S du/deta times it the production of (39), whichever the velocity follows."""
        s = self.params.shear_54
        return 1.0 - s + s * c["F0"]

    def local_rates(self, nu, z, w, q):
        """d/deta of (nu, w, u, q, psi) and the production and dissipation, (27)-(33)."""
        return gen_system.local_rates(nu, z, w, q, self.p, self.closure)

    def w_from(self, N, phi):
        """w from (30): w^2 = N/(nu F0(nu))."""
        _, _, c = self.coefficients(phi)
        return np.sqrt(N / c["G"])

    #: what :meth:`phi_for_G` does with a target that no phi in [lo, hi] reaches
    OUTSIDE = ("raise", "end")

    def phi_for_G(self, G_target, lo=-45.0, hi=45.0, outside="raise"):
        """phi in [lo, hi] with nu F0(nu) = G_target (G increases with nu).

        Newton on ln G(phi) = ln G_target, started from a 91-point table of ln G over
        [lo, hi] and kept inside the bracket of the table; d ln G/d phi = (dG/dnu / G) nu z
        since d nu/d phi = nu z.  It converges to round-off in 3-6 iterations; any entry that
        does not falls back to bisection, 80 halvings of [lo, hi] (below 1e-22, the
        double-precision floor).

        A target outside [G(lo), G(hi)] (or not a number) has no phi in [lo, hi].  With
        ``outside="raise"`` (the default) that is a ValueError naming the first such entry and
        the reachable range; with ``outside="end"`` it gets the end of [lo, hi] it lies beyond
        (``lo`` for a NaN), which is where 80 bisections of [lo, hi] end too, to the last bit:
        the caller says so where it relies on it.
        """
        if outside not in self.OUTSIDE:
            raise ValueError(f"outside = {outside!r} is not valid; allowed: {', '.join(map(repr, self.OUTSIDE))}")
        G_target = np.asarray(G_target, dtype=float)
        grid, cg, lg = self._G_table(float(lo), float(hi))
        with np.errstate(divide="ignore", invalid="ignore"):
            lt = np.log(G_target)
        if outside == "raise":
            bad = ~((lt >= lg[0]) & (lt <= lg[-1]))        # NaN compares False: bad too
            if bad.any():
                i = int(np.flatnonzero(bad.ravel())[0])
                where = f" (entry {i} of {bad.size})" if G_target.ndim else ""
                raise ValueError(f"G_target = {float(G_target.ravel()[i])!r}{where} is not valid; allowed: a number in "
                                 f"[{cg['G'][0]:.6g}, {cg['G'][-1]:.6g}], the values of G = nu F0(nu) over "
                                 f"phi in [{lo:g}, {hi:g}] (outside='end' takes the end of that range instead)")
        inside = (lt > lg[0]) & (lt < lg[-1]) & np.isfinite(lt)
        phi = np.interp(lt, lg, grid)
        k = np.clip(np.searchsorted(lg, lt), 1, grid.size - 1)
        a, b = grid[k - 1], grid[k]                       # a bracket of the root
        done = ~inside
        for _ in range(12):
            # G and dG/dnu are among the coefficient values: no derivative of chi is needed
            nu, z, c = self.values(phi)
            f = np.log(c["G"]) - lt
            a = np.where(f < 0, phi, a)
            b = np.where(f > 0, phi, b)
            step = f / (c["dG_dnu"] / c["G"] * nu * z)
            new = phi - step
            new = np.where((new > a) & (new < b), new, 0.5 * (a + b))   # stay in the bracket
            conv = np.abs(new - phi) <= 4e-16 * np.maximum(1.0, np.abs(phi))
            phi = np.where(done, phi, new)
            done |= conv
            if done.all():
                break
        if not done.all():
            phi = np.where(done, phi, self._bisect_G(G_target, lo, hi))
        # a target at G(lo) or G(hi) exactly, or (outside="end") beyond it or not a number: that end
        return np.where(inside, phi, np.where(lt >= lg[-1], hi, lo))

    def _G_table(self, lo, hi):
        """phi_for_G's 91-point table over [lo, hi]: (phi, coefficients, ln G), computed once per
        Problem and range (a census starts every batch of trajectories from it)."""
        tables = self.__dict__.setdefault("_G_tables", {})
        if (lo, hi) not in tables:
            grid = np.linspace(lo, hi, 91)
            _, _, cg = self.coefficients(grid)
            tables[(lo, hi)] = (grid, cg, np.log(cg["G"]))
        return tables[(lo, hi)]

    def _bisect_G(self, G_target, lo, hi, iters=80):
        a = np.full(G_target.shape, lo)
        b = np.full(G_target.shape, hi)
        for _ in range(iters):
            c = 0.5 * (a + b)
            _, _, co = self.coefficients(c)
            up = co["G"] < G_target
            a = np.where(up, c, a)
            b = np.where(up, b, c)
        return 0.5 * (a + b)

    # -- the wall conditions (49), (50), generated ----------------------------
    def slip(self, nu, w):
        """u_w at a wall state (nu, w): the wall's momentum condition ((49) for the bumpy wall)."""
        nu = np.asarray(nu, dtype=float)
        return self.wall.slip(nu, 1.0 - nu / NU_M, w, self.p, self.k, self.closure)[0]

    def slip_phi(self, phi, w):
        """u_w at a wall state given by phi (no cancellation near packing)."""
        nu, z = nu_z_from_phi(phi)
        return self.wall.slip(nu, z, w, self.p, self.k, self.closure)[0]

    def energy_flux(self, u, w, phi):
        """q(0) = K_w/N_w at the wall state (phi, w) with slip u: the wall's energy condition ((50) for
        the bumpy wall, tan(alpha) u_w - (3/2) C_w w_w, its negative with ``wall_energy_sign = "printed"``)."""
        nu, z = nu_z_from_phi(phi)
        return self.wall.energy_flux(u, w, nu, z, self.p, self.k, self.closure)[0]

    def energy_flux_parts(self, u, phi):
        """(a, b) with q(0) = a + b w at slip u and wall state phi (every wall's flux is linear in w)."""
        nu, z = nu_z_from_phi(phi)
        a, b = self.wall.energy_flux_parts(u, nu, z, self.p, self.k, self.closure)
        return a, b

    @property
    def tan_a(self):
        return self.params.tan_a

    @property
    def cos_a(self):
        return self.params.cos_a


__all__ = ["NU_M", "Params", "Problem"]
