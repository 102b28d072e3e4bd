"""Fluctuation-energy budget of a scene, computed without solving: where the energy goes.

The local production/dissipation ratio and the wall's net supply depend on nu alone
(w cancels), so they can be tabulated before any solve and used to explain, or rule
out, steady flows:

* P/eps = tan^2(alpha) nu F0 / (F1 F2) = tan^2(alpha) F0^2/(F1 alpha_0 chi xi), xi = (1 + r)(1 - r + 2 mu),
  from (31), (32), (36), (38) and S/N = tan(alpha) (52);
* q_w/w = tan(alpha) u_w/w - (3/2) C_w, the energy flux into the flow at the wall per
  unit N and w, from the derived (49) and (50);
* when P/eps < 1 for every nu, the energy equation (29) makes K decrease strictly, and
  K -> 0 at the free surface, so K > 0 everywhere: the wall must supply energy,
  q_w(nu_w) > 0, and then dw/deta < 0 (33), w <= w_wall.  The budget
  N0 q_w = int (eps - P) d(eta) <= w_wall max(F2/nu) N0^2 / (2 cos alpha) then confines
  the wall state to  0 < q_w/w (nu_w) <= max(F2/nu) holdup / 2.  If no nu_w satisfies
  this, no steady flowing state exists (this needs the energy flux without the
  concentration-gradient term).  On the samples, a wall state is admissible when it, or the
  interval to a neighbouring sample over which q_w/w passes through (0, max(F2/nu) holdup/2],
  satisfies this (q_w/w is continuous in nu_w);
* the conduction length at the wall l_c = w_w/|dw/deta|_w = k3/(G q_w/w), using
  N0 = G w_w^2 (30): how far from the wall its energy supply can be conducted.

Existence without the solver (:func:`existence_bound`).  The ratio P/eps and q_w/w do not
depend on the holdup, so five cases follow from the tables alone:

* **no flow, dissipative** - P/eps < 1 at every nu and q_w <= 0 at every wall state: K
  must be positive everywhere but the wall cannot supply energy.  No steady flow at any
  holdup.
* **minimum holdup** - P/eps < 1 at every nu, q_w > 0 at every wall state: the bound
  above holds only if holdup >= m_min = 2 min_{nu_w} (q_w/w) / max(F2/nu).  The minimum and
  the maximum are refined between the samples (a bounded Brent search on the two intervals
  beside the extreme sample), so that m_min is not raised by the sampling;
* **wall source and sink** - P/eps < 1 at every nu, q_w > 0 at some wall states and <= 0 at
  others: q_w/w is continuous in nu_w, so it takes every small positive value, and the bound
  confines the wall state but excludes no holdup.  (Before this case was split off, m_min took
  the smallest positive sample and was not a bound: figure 5 under b_reading linear,
  g2_prefactor sigma0_over_sigma, f0_collision mu, f3_bracket nu_chi has a flowing state at
  holdup 3.282 where that m_min said 3.713.)
* **no flow, productive** - P/eps > 1 at every nu and q_w >= 0 at every wall state: then
  (29) makes K increase with eta, so K < 0 below the surface (K -> 0 there), and the
  wall, which must absorb -K_w > 0, supplies energy instead.  No steady flow at any
  holdup: the layer gains energy everywhere and accelerates.
* **wall sink** - P/eps > 1 at every nu, q_w < 0 for some wall states: a steady flow
  needs its wall state among those (K < 0, w increasing upward); no holdup bound follows.
* otherwise (P/eps crosses 1) the budget bounds nothing.

Each rests on: S/N = tan(alpha) (52) and the local rates (31)-(33) of the scene's reading,
closure and form switches (``f0_collision`` changes F0 and with it P/eps, by (F0 of (34)/F0 of
(8))^2; the production keeps (38)'s shear rate whatever ``shear_rate`` says); (49) and (50) with
the scene's sign of (50) (derived: the flux into the flow is S_w u_w - D_w; ``wall_energy_sign
= "printed"`` reverses it, and q_w below is whatever the scene's wall condition sets); no
concentration-gradient flux in (11) (with it, K is not -k3 dw/deta and
the sign argument fails: the bound is then not applied); K -> 0 at the free surface; and
the nu tables ``NU_SAMPLES`` (141 samples: "every nu" means every sample).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import NU_M, phi_from_nu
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
    admissible_wall: np.ndarray | None    # mask over nu; None when the bound does not apply
    holdup: float

    @property
    def bound_applies(self) -> bool:
        return self.admissible_wall is not None

    @property
    def excludes_flow(self) -> bool:
        """True when the budget proves that no steady flowing state exists."""
        return self.bound_applies and not bool(np.any(self.admissible_wall))

    def admissible_range(self):
        """(min, max) of the sampled wall volume fractions the budget allows, or None."""
        if not self.bound_applies or self.excludes_flow:
            return None
        v = self.nu[self.admissible_wall]
        return float(v.min()), float(v.max())

    def verdict(self) -> str:
        if not self.bound_applies:
            return "bound n/a (production exceeds dissipation at some nu)"
        if self.excludes_flow:
            return "NO steady flow can exist (no wall state satisfies the budget)"
        lo, hi = self.admissible_range()
        return f"wall nu must lie in [{lo:.6g}, {hi:.6g}] (sampled)"

    def describe(self) -> str:
        r = self.production_over_dissipation
        q = self.wall_supply_per_w
        s = (f"energy budget: bulk production/dissipation {r.min():.3g}..{r.max():.3g}, "
             f"wall net supply q_w/w {q.min():.3g}..{q.max():.3g}; {self.verdict()}")
        lc = self.conduction_length[-1]
        if math.isfinite(lc):
            s += f"; conduction length at a packed wall {lc:.3g} d"
        return s


#: The cases of :func:`existence_bound` and what each says.
BOUND_CASES = {
    "no_flow_dissipative": "no steady flow at any holdup: the bulk dissipates more than it produces at "
                           "every nu and the wall is a net sink at every wall state",
    "min_holdup": "steady flow needs holdup >= m_min: only the wall supplies energy",
    "wall_mixed": "steady flow needs a wall state that supplies energy (q_w > 0), and some do; q_w/w takes every "
                  "small positive value, so no holdup bound",
    "no_flow_productive": "no steady flow at any holdup: the bulk produces more than it dissipates at every "
                          "nu and the wall is a net source at every wall state",
    "wall_sink": "steady flow needs a wall state that absorbs energy (q_w < 0); no holdup bound",
    "none": "no bound: production and dissipation cross (P/eps = 1 at some nu)",
    "not_applied": "not applied: the concentration-gradient flux is on",
}
#: What every bound rests on (see the module docstring).
BOUND_ASSUMPTIONS = (
    "S/N = tan(alpha) (52) and the local rates (31)-(33) of the scene's reading and closure",
    "the wall slip (49) and the derived sign of the wall energy flux (50): flux into the flow = S_w u_w - D_w",
    "no concentration-gradient flux in (11), so that K = -k3 dw/deta",
    "K -> 0 at the free surface",
    f"'every nu' means every one of the {NU_SAMPLES.size} samples NU_SAMPLES (1e-5 to nu_m (1 - 1e-8))",
)


@dataclass(frozen=True)
class ExistenceBound:
    """What the energy budget alone says about steady flows of a scene at any holdup.

    Attributes
    ----------
    case : str
        A key of ``BOUND_CASES``.
    min_holdup : float
        m_min of the "min_holdup" case, in d; NaN otherwise.
    ratio_range, wall_supply_range : tuple of float
        (min, max) of P/eps over the nu samples and of q_w/w over the wall states.
    """

    case: str
    min_holdup: float
    ratio_range: tuple
    wall_supply_range: tuple

    def excludes(self, holdup: float) -> bool:
        """True when no steady flowing state can exist at ``holdup``."""
        if self.case in ("no_flow_dissipative", "no_flow_productive"):
            return True
        return self.case == "min_holdup" and holdup < self.min_holdup

    @property
    def statement(self) -> str:
        s = BOUND_CASES[self.case]
        if self.case == "min_holdup":
            s = s.replace("m_min", f"m_min = {self.min_holdup:.4g}")
        return s


def existence_bound(P: Problem) -> ExistenceBound:
    """The existence bound of ``P``'s scene (module docstring); independent of its holdup."""
    b = energy_budget(P)
    r, q = b.production_over_dissipation, b.wall_supply_per_w
    m_min = math.nan
    if P.scene.model.concentration_gradient_flux:
        case = "not_applied"
    elif r.max() < 1:
        if q.max() <= 0:
            case = "no_flow_dissipative"
        elif q.min() <= 0:
            case = "wall_mixed"
        else:
            case = "min_holdup"
            q_min = _refined(lambda phi: _wall_supply(P, phi), b.nu, q, "min")
            f_max = _refined(lambda phi: _f2_over_nu(P, phi), b.nu, b.F2_over_nu, "max")
            m_min = float(2.0 * q_min / f_max)
    elif r.min() > 1:
        case = "no_flow_productive" if q.min() >= 0 else "wall_sink"
    else:
        case = "none"
    return ExistenceBound(case=case, min_holdup=m_min, ratio_range=(float(r.min()), float(r.max())),
                          wall_supply_range=(float(q.min()), float(q.max())))


def _wall_supply(P: Problem, phi, c=None):
    """q_w/w at the wall states phi (nu_w): (50) per unit w, with the wall's w from (30) at N = N0
    (``c``: the coefficients at phi, if already computed)."""
    c = P.coefficients(phi)[2] if c is None else c
    w_a = np.sqrt(P.N0 / c["G"])
    return P.energy_flux(P.slip_phi(phi, w_a), w_a, phi) / w_a


def _f2_over_nu(P: Problem, phi):
    nu, _, c = P.coefficients(phi)
    return c["F2"] / nu


def _refined(f, nu, values, which):
    """The minimum (``which`` "min") or maximum of f over nu between the samples: a bounded Brent
    search on each interval beside the extreme sample, in phi, never worse than the samples."""
    values = np.asarray(values, dtype=float)
    sign = 1.0 if which == "min" else -1.0
    k = int(np.argmin(sign * values))
    best = float(values[k])
    phis = phi_from_nu(np.asarray(nu, dtype=float))
    for lo, hi in ((k - 1, k), (k, k + 1)):
        if lo < 0 or hi >= phis.size:
            continue
        a, b = sorted((float(phis[lo]), float(phis[hi])))
        from scipy.optimize import minimize_scalar     # here, not at import: a census imports no SciPy
        res = minimize_scalar(lambda x: sign * float(f(np.array([x]))[0]), bounds=(a, b), method="bounded",
                              options={"xatol": 1e-10 * max(1.0, abs(a), abs(b))})
        if np.isfinite(res.fun):
            best = min(best, sign * float(res.fun)) if which == "min" else max(best, -float(res.fun))
    return best


def _admissible(q, bound):
    """Mask of the samples next to a wall state with 0 < q_w/w <= bound: a sample inside, or either end
    of an interval between neighbouring samples over which q (continuous in nu_w) passes through
    (0, bound], so that a sign change between two samples is never read as "no wall state"."""
    inside = (q > 0) & (q <= bound)
    lo, hi = np.minimum(q[:-1], q[1:]), np.maximum(q[:-1], q[1:])
    crosses = (hi > 0) & (lo <= bound)
    out = inside.copy()
    out[:-1] |= crosses
    out[1:] |= crosses
    return out


def energy_budget(P: Problem) -> EnergyBudget:
    """Tabulate the budget of ``P`` over NU_SAMPLES."""
    nu_s = NU_SAMPLES
    phi = phi_from_nu(nu_s)
    nu, _, c = P.coefficients(phi)
    ratio = P.tan_a**2 * nu * c["F0"] / (c["F1"] * c["F2"])
    qw = _wall_supply(P, phi, c)
    F2nu = c["F2"] / nu
    cg = P.scene.model.concentration_gradient_flux
    admissible = None
    if ratio.max() < 1 and not cg:
        admissible = _admissible(qw, F2nu.max() * P.holdup / 2)
    lc = np.where(qw > 0, c["k3"] / (c["G"] * np.where(qw > 0, qw, 1.0)), np.nan)
    return EnergyBudget(nu=nu, production_over_dissipation=ratio, wall_supply_per_w=qw,
                        F2_over_nu=F2nu, conduction_length=lc, admissible_wall=admissible, holdup=P.holdup)
