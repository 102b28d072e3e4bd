"""The numeric problem of one scene: parameter vector, wall constants, generated variant.

A ``Problem`` is what the solvers share: it turns a :class:`~bvp_chute.scene.Scene`
into the plain floats and arrays the generated functions take, and evaluates the
local quantities of the model (N, S, K, w, production, dissipation) from states.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _generated as gen
from .model import NU_M, WallConstants, nu_z_from_phi, variant_module, wall_constants
from .scene import Scene

PARAM_NAMES = gen.PARAM_NAMES


@dataclass(frozen=True)
class Problem:
    """Scene-derived constants for a fixed holdup.

    Attributes
    ----------
    scene : Scene
    holdup : float
        m = int nu d(eta), units of d.
    N0 : float
        Normal stress at the wall, N(0) = m cos(alpha) (from (27) integrated).
    wall : WallConstants
    p : ndarray
        Parameter vector in the order of ``PARAM_NAMES``.
    """

    scene: Scene
    holdup: float
    N0: float
    wall: WallConstants
    p: np.ndarray
    mod: object

    @classmethod
    def from_scene(cls, scene: Scene, holdup: float | None = None) -> "Problem":
        m = float(scene.holdup if holdup is None else holdup)
        if not m > 0:
            raise ValueError(f"holdup = {m!r} is not valid; allowed: holdup > 0")
        a = scene.alpha
        wc = wall_constants(scene.s_hat, scene.d_hat, scene.r_w, scene.mu_w, scene.model)
        N0 = m * math.cos(a)
        p = np.array([math.tan(a), math.cos(a), N0, scene.r, scene.mu,
                      wc.G1, wc.C_w, wc.g2a, wc.g2b, wc.b0, wc.b1, wc.b2], dtype=float)
        return cls(scene=scene, holdup=m, N0=N0, wall=wc, p=p, mod=variant_module(scene.model))

    # -- model evaluations -------------------------------------------------
    def coefficients(self, phi):
        nu, z = nu_z_from_phi(phi)
        vals = self.mod.coefficients(nu, z, self.scene.r, self.scene.mu)
        return nu, z, dict(zip(gen.COEFFICIENT_NAMES, vals))

    def w_from(self, N, phi):
        """w from (30): w^2 = N/(nu F0(nu))."""
        _, _, c = self.coefficients(phi)
        return np.sqrt(N / c["G"])

    def phi_for_G(self, G_target, lo=-45.0, hi=45.0, iters=80):
        """phi with nu F0(nu) = G_target (G is increasing in nu), vectorised bisection."""
        G_target = np.asarray(G_target, dtype=float)
        a = np.full(G_target.shape, lo)
        b = np.full(G_target.shape, hi)
        for _ in range(iters):
            c = 0.5 * (a + b)
            _, _, co = self.coefficients(c)
            up = co["G"] < G_target
            a = np.where(up, c, a)
            b = np.where(up, b, c)
        return 0.5 * (a + b)

    @property
    def tan_a(self):
        return self.p[0]

    @property
    def cos_a(self):
        return self.p[1]


__all__ = ["Problem", "PARAM_NAMES", "NU_M"]
