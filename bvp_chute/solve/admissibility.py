"""Is a converged steady state a flow?  The classes ``flowing``, ``near_packed``, ``plug``, ``nonphysical``.

A converged solution of the boundary-value problem is a candidate; what it is follows from
its profile, not from the solver's convergence.  Four classes, tested in this order (the
first that applies):

``nonphysical``
    The profile breaks a sign the physics fixes: the slip velocity u_w <= 0 (the wall's
    shear work S_w u_w <= 0: a stationary wall would drive the material up the slope), a
    shear rate du/deta < 0 somewhere, w <= 0 somewhere, or more than ``OUTSIDE_TOL`` of the
    holdup above the computed domain (the free surface is not in the solution).
``plug``
    A jammed region holding at least ``PLUG_HOLDUP_SHARE`` of the holdup while carrying less
    than ``PLUG_VELOCITY_SHARE`` of the velocity increase u(top) - u(wall): a rigid block
    riding on a sheared layer, not the flow the paper draws.  Jammed means either

    * a packing gap z = 1 - nu/nu_m below ``JAM_GAP`` (any particles).  At z = 1e-5 the
      mean free path d/(6 sqrt2 nu chi) under (6) is 2.7e-5 d: collisions between smooth
      spheres no longer describe the contacts (real grains touch through asperities of
      order 1e-4 d); or
    * nu at or above the jamming fraction ``jamming_fraction(mu)`` < nu_m, the volume
      fraction at which sheared spheres of friction coefficient mu jam (see
      ``JAMMING_FRACTIONS``): 0.639 for frictionless spheres (random close packing, already
      below the model's nu_m = 0.644), lower for frictional ones.
``near_packed``
    Not a plug, but the part of the column within ``NEAR_PACKED_GAPS[0]`` = 1 % of nu_m
    (nu >= 0.6376) holds at least ``NEAR_PACKED_SHARE`` of the holdup.  There chi of (6) is
    above 61 and the mean free path d/(6 sqrt2 nu chi) below 3.0e-3 d (6.2e-4 d within 0.1 %):
    a column of enduring contacts, sheared or not, not the collisional flow the theory
    describes and the paper draws.  The numbers that decided the threshold: a scene with
    figure 3's walls at holdup 8 (b_reading linear, b_length sigma, g2_prefactor sigma0_over_d)
    has 75 % of its holdup within 1 % of nu_m and 56 % within 0.1 %, yet shears throughout, so
    the plug rule misses it; of the report's states every flow has 0-11 % of its holdup within
    1 % of nu_m and every near-packed column 36-100 %, so 25 % sits in the gap (README, "Is it
    a flow?", gives what moves over a factor 3 of it).  The shares within 1 %, 0.1 % and
    0.01 % (``NEAR_PACKED_GAPS``) are recorded for every state.
``flowing``
    None of these.  Only a flowing state is a success.

The thresholds are stated once here (``CRITERIA``) and every Solution records the numbers
behind its verdict.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..model import nu_z_from_phi

#: The classes, in order of preference when a case has several states (a flow first).
CLASSES = ("flowing", "near_packed", "plug", "nonphysical")

#: Packing gap z = 1 - nu/nu_m below which the material counts as jammed (see module docstring).
JAM_GAP = 1e-5
#: A jammed region holding at least this share of the holdup ...
PLUG_HOLDUP_SHARE = 0.25
#: ... and carrying less than this share of the velocity increase makes the state a plug.
PLUG_VELOCITY_SHARE = 0.05
#: Packing gaps z = 1 - nu/nu_m of the near-packed shares: within 1 %, 0.1 % and 0.01 % of nu_m.
NEAR_PACKED_GAPS = (1e-2, 1e-3, 1e-4)
#: A state whose part within NEAR_PACKED_GAPS[0] of nu_m holds at least this share of the holdup is
#: near_packed (module docstring).
NEAR_PACKED_SHARE = 0.25
#: More than this share of the holdup above the computed domain is "material outside": the
#: free surface is not in the solution (the default truncation x_top = 25 leaves e^-25).
OUTSIDE_TOL = 1e-2

#: (mu, nu_J): approximate (+- 0.01) volume fractions at which sheared assemblies of
#: frictional spheres jam, from discrete-element studies: 0.639 for frictionless spheres
#: (random close packing; O'Hern et al. 2003, Phys. Rev. E 68, 011306), falling with mu to
#: about 0.58 for mu ~ 1 (Silbert 2010, Soft Matter 6, 2918; Chialvo, Sun & Sundaresan
#: 2012, Phys. Rev. E 85, 021305).  Interpolated linearly; constant beyond the ends.
JAMMING_FRACTIONS = ((0.0, 0.639), (0.1, 0.61), (0.5, 0.587), (1.0, 0.58))

CRITERIA = {
    "jam_gap": JAM_GAP,
    "plug_holdup_share": PLUG_HOLDUP_SHARE,
    "plug_velocity_share": PLUG_VELOCITY_SHARE,
    "outside_tol": OUTSIDE_TOL,
    "near_packed_gaps": NEAR_PACKED_GAPS,
    "near_packed_share": NEAR_PACKED_SHARE,
    "jamming_fractions": JAMMING_FRACTIONS,
}


def near_packed_shares(z, dm, holdup) -> dict:
    """{gap: share of the holdup where z < gap} for every gap of NEAR_PACKED_GAPS.

    ``z`` and ``dm`` are the packing gap and the holdup increment of the same pieces of the column
    (Gauss points with their weights, or midpoints of census steps)."""
    z, dm = np.asarray(z, dtype=float), np.asarray(dm, dtype=float)
    return {g: float(np.nansum(np.where(z < g, dm, 0.0), axis=0) / holdup) for g in NEAR_PACKED_GAPS}


def near_packed_reason(shares: dict) -> str:
    """Why a state is near_packed, or "" when it is not (``shares`` from :func:`near_packed_shares`)."""
    g = NEAR_PACKED_GAPS
    if not shares[g[0]] >= NEAR_PACKED_SHARE:
        return ""
    return (f"near-packed: {shares[g[0]]:.0%} of the holdup lies within {g[0]:.0%} of nu_m ({shares[g[1]]:.0%} within "
            f"{g[1]:.1%}, {shares[g[2]]:.0%} within {g[2]:.2%}), at least {NEAR_PACKED_SHARE:.0%}: a column of "
            "enduring contacts, not a collisional flow")


#: said of every state on a wall whose conditions leave the slip free (Jenkins' flat wall sliding)
SLIP_FREE = ("the {wall} wall's conditions leave the slip velocity free (a block sliding at any speed): "
             "velocities are relative to the wall's sliding speed, u_w = 0 by convention")


def sheared_class(plug_reasons, shares: dict) -> tuple:
    """(verdict, reasons) of a state that is not nonphysical: "plug" when ``plug_reasons`` (the
    jammed-block tests that fired) is not empty, else "near_packed" by ``shares``
    (:func:`near_packed_shares`), else "flowing".  Both classifiers (collocation and census) end here."""
    if plug_reasons:
        return "plug", list(plug_reasons)
    why = near_packed_reason(shares)
    return ("near_packed", [why]) if why else ("flowing", [])


def jamming_fraction(mu: float) -> float:
    """nu_J(mu) from ``JAMMING_FRACTIONS`` (linear interpolation, constant beyond the ends)."""
    m, v = zip(*JAMMING_FRACTIONS)
    return float(np.interp(float(mu), m, v))


@dataclass(frozen=True)
class Admissibility:
    """The physical class of one converged state and the numbers behind it.

    Attributes
    ----------
    verdict : {"flowing", "near_packed", "plug", "nonphysical"}
    reasons : tuple of str
        Why (empty for a flowing state).
    slip_velocity : float
        u_w, in (dg)^1/2.
    wall_shear_work : float
        S_w u_w = tan(alpha) N_0 u_w, in rho_0 (dg)^3/2.
    min_shear_rate : float
        Smallest du/deta over the mesh nodes, in (g/d)^1/2.
    min_w : float
        Smallest w over the mesh nodes.
    outside_share : float
        Share of the holdup above the computed domain.
    min_packing_gap : float
        Smallest z = 1 - nu/nu_m.
    jammed_holdup_share, jammed_velocity_share : float
        Share of the holdup in the region z < JAM_GAP, and the share of the velocity
        increase u(top) - u(wall) carried across it.
    jamming_fraction : float
        nu_J(mu) of ``JAMMING_FRACTIONS``.
    frictional_jammed_holdup_share, frictional_jammed_velocity_share : float
        The same shares for the region nu >= nu_J(mu).
    near_packed_shares : dict
        {gap: share of the holdup where 1 - nu/nu_m < gap} for the gaps of NEAR_PACKED_GAPS.
    """

    verdict: str
    reasons: tuple
    slip_velocity: float
    wall_shear_work: float
    min_shear_rate: float
    min_w: float
    outside_share: float
    min_packing_gap: float
    jammed_holdup_share: float
    jammed_velocity_share: float
    jamming_fraction: float = math.nan
    frictional_jammed_holdup_share: float = math.nan
    frictional_jammed_velocity_share: float = math.nan
    near_packed_shares: dict = None

    @property
    def flowing(self) -> bool:
        return self.verdict == "flowing"

    def numbers(self) -> dict:
        """The numbers behind the verdict (JSON-ready)."""
        d = asdict(self)
        d.pop("verdict")
        d.pop("reasons")
        shares = d.pop("near_packed_shares") or {}
        d = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}
        d["near_packed_shares"] = {f"{g:g}": v for g, v in shares.items()}
        return d


def _shares(jammed, dm, du, holdup, du_total):
    hs = float(np.sum(dm[jammed])) / holdup
    vs = float(np.sum(du[jammed])) / du_total if du_total > 0 else math.nan
    return hs, vs


def _is_plug(hs, vs):
    return hs >= PLUG_HOLDUP_SHARE and math.isfinite(vs) and vs < PLUG_VELOCITY_SHARE


def classify(pr) -> Admissibility:
    """Classify the converged profile ``pr`` (a :class:`bvp_chute.solve.solution.Profiles`: what is read
    of it is ``P``, ``s``, ``node_states()`` and ``gauss_states()``).

    Shares are integrals over the mesh with 6 Gauss points per interval (the indicator of
    the jammed region is evaluated at each point): holdup share int_jammed nu deta / m,
    velocity share int_jammed du / (u_top - u_wall).
    """
    P = pr.P
    sc = P.scene
    nodes = pr.node_states()
    nu_n, z_n, c_n = P.coefficients(nodes["phi"])
    w_n = np.sqrt(nodes["N"] / c_n["G"])
    shear = nodes["du"] / nodes["deta"]
    pts, wts, st = pr.gauss_states()
    nu, z = nu_z_from_phi(st["phi"])
    dm = nu * st["deta"] * wts
    du = st["du"] * wts
    du_total = float(nodes["u"][-1] - nodes["u"][0])
    outside = float(nodes["N"][-1] / (P.cos_a * P.holdup))
    slip = float(nodes["u"][0])
    work = float(P.tan_a * P.N0 * slip)
    hs, vs = _shares(z < JAM_GAP, dm, du, P.holdup, du_total)
    nuJ = jamming_fraction(sc.mu)
    fhs, fvs = _shares(nu >= nuJ, dm, du, P.holdup, du_total)
    near = near_packed_shares(z, dm, P.holdup)
    reasons = []
    if P.slip_determined and slip <= 0:
        reasons.append(f"slip velocity u_w = {slip:.4g} <= 0: the wall's shear work S_w u_w = {work:.3g} "
                       "is not positive, so a stationary wall would drive the material up the slope")
    if float(np.min(shear)) < 0:
        reasons.append(f"the shear rate du/deta falls to {float(np.min(shear)):.3g} < 0")
    if float(np.min(w_n)) <= 0 or not np.all(np.isfinite(w_n)):
        reasons.append(f"w falls to {float(np.nanmin(w_n)):.3g} <= 0")
    if outside > OUTSIDE_TOL:
        reasons.append(f"{outside:.3g} of the holdup lies above the computed domain (more than "
                       f"{OUTSIDE_TOL:g}): the free surface is not in the solution")
    if reasons:
        verdict = "nonphysical"
    else:
        if _is_plug(hs, vs):
            reasons.append(f"a jammed region (packing gap 1 - nu/nu_m < {JAM_GAP:g}) holds {hs:.0%} of the "
                           f"holdup but carries {vs:.1%} of the velocity increase u(top) - u(wall) "
                           f"(a plug: at least {PLUG_HOLDUP_SHARE:.0%} and below {PLUG_VELOCITY_SHARE:.0%})")
        if _is_plug(fhs, fvs):
            reasons.append(f"the region above the jamming fraction nu_J(mu = {sc.mu:g}) = {nuJ:.3f} of sheared "
                           f"spheres holds {fhs:.0%} of the holdup but carries {fvs:.1%} of the velocity "
                           "increase")
        verdict, reasons = sheared_class(reasons, near)
    if not P.slip_determined:
        reasons = list(reasons) + [SLIP_FREE.format(wall=sc.wall)]
    return Admissibility(verdict=verdict, reasons=tuple(reasons), slip_velocity=slip, wall_shear_work=work,
                         min_shear_rate=float(np.min(shear)), min_w=float(np.nanmin(w_n)),
                         outside_share=outside, min_packing_gap=float(np.min(z_n)),
                         jammed_holdup_share=hs, jammed_velocity_share=vs, jamming_fraction=nuJ,
                         frictional_jammed_holdup_share=fhs, frictional_jammed_velocity_share=fvs,
                         near_packed_shares=near)


__all__ = ["Admissibility", "CLASSES", "CRITERIA", "JAM_GAP", "JAMMING_FRACTIONS", "NEAR_PACKED_GAPS",
           "NEAR_PACKED_SHARE", "OUTSIDE_TOL", "PLUG_HOLDUP_SHARE", "PLUG_VELOCITY_SHARE", "classify",
           "jamming_fraction", "near_packed_reason", "near_packed_shares", "sheared_class"]
