"""Fluctuation-energy budget of a scene, computed without solving: where the energy goes.

The local production/dissipation ratio and the wall's net supply depend on nu alone
(w cancels), so they can be tabulated before any solve and used to explain, or rule
out, steady flows:

* P/eps = tan^2(alpha) nu F0 / (F1 F2), from (31), (32), (38) and S/N = tan(alpha) (52);
* q_w/w = tan(alpha) u_w/w - (3/2) C_w, the energy flux into the flow at the wall per
  unit N and w, from the derived (49) and (50);
* when P/eps < 1 for every nu and q_w > 0, the energy equation (29) makes K decrease
  monotonically to 0, so K > 0, dw/deta < 0 (33) and w <= w_wall.  Then the budget
  N0 q_w = int (eps - P) d(eta) <= w_wall max(F2/nu) N0^2 / (2 cos alpha) requires
  holdup >= 2 min(q_w/w) / max(F2/nu).  Below that no steady flowing state exists
  (this needs the energy flux without the concentration-gradient term);
* the conduction length at the wall l_c = w_w/|dw/deta|_w = k3/(G q_w/w), using
  N0 = G w_w^2 (30): how far from the wall its energy supply can be conducted.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import NU_M, phi_from_nu
from .problem import Problem

#: nu samples: dilute (log), bulk (linear) and the approach to packing (log in the gap)
NU_SAMPLES = np.concatenate([np.logspace(-5, -1, 30), np.linspace(0.1, 0.64, 60)[1:],
                             NU_M * (1 - np.logspace(-3, -8, 12))])


@dataclass(frozen=True)
class EnergyBudget:
    """Budget quantities over NU_SAMPLES (see module docstring).  All dimensionless."""

    nu: np.ndarray
    production_over_dissipation: np.ndarray
    wall_supply_per_w: np.ndarray
    F2_over_nu: np.ndarray
    conduction_length: np.ndarray
    holdup_bound: float           # nan when the bound does not apply
    holdup: float

    @property
    def excludes_flow(self) -> bool:
        """True when the bound proves that no steady flowing state exists."""
        return math.isfinite(self.holdup_bound) and self.holdup < self.holdup_bound

    def describe(self) -> str:
        r = self.production_over_dissipation
        q = self.wall_supply_per_w
        s = (f"energy budget: bulk production/dissipation {r.min():.3g}..{r.max():.3g}, "
             f"wall net supply q_w/w {q.min():.3g}..{q.max():.3g}")
        if math.isfinite(self.holdup_bound):
            s += (f"; a steady flow needs holdup >= {self.holdup_bound:.4g} "
                  f"({'violated: NO steady flow exists' if self.excludes_flow else 'satisfied'})")
        lc = self.conduction_length[-1]
        if math.isfinite(lc):
            s += f"; conduction length at a packed wall {lc:.3g} d"
        return s


def energy_budget(P: Problem) -> EnergyBudget:
    """Tabulate the budget of ``P`` over NU_SAMPLES."""
    nu_s = NU_SAMPLES
    phi = phi_from_nu(nu_s)
    nu, _, c = P.coefficients(phi)
    ratio = P.tan_a**2 * nu * c["F0"] / (c["F1"] * c["F2"])
    ya = np.zeros((4, nu.size))
    ya[2] = phi
    # bc residual 1 is u_a - slip(nu_a, w_a): with u_a = 0 it is -slip at w_a = (N0/G)^1/2
    slip = -np.array([P.mod.bc_overburden(ya[:, k], ya[:, k], P.p)[1] for k in range(nu.size)])
    w_a = np.sqrt(P.N0 / c["G"])
    qw = P.tan_a * slip / w_a - 1.5 * P.wall.C_w
    F2nu = c["F2"] / nu
    cg = P.scene.model.concentration_gradient_flux
    bound = 2 * qw.min() / F2nu.max() if (ratio.max() < 1 and qw.min() > 0 and not cg) else math.nan
    lc = np.where(qw > 0, c["k3"] / (c["G"] * np.where(qw > 0, qw, 1.0)), np.nan)
    return EnergyBudget(nu=nu, production_over_dissipation=ratio, wall_supply_per_w=qw,
                        F2_over_nu=F2nu, conduction_length=lc, holdup_bound=bound, holdup=P.holdup)
