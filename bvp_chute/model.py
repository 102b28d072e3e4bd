"""Model options and the thin numeric layer over the generated functions.

This is where a scene's ``[model]`` choices select a generated variant (so optional
physics costs nothing when off) and where the readings of the paper that the
derivation cannot decide are turned into numbers.  Nothing here imports SymPy.

Friction needs no variant of its own: mu and mu_w enter the model only through the
constants (1 + r)(1 - r + 2 mu) and (1 - r_w + f_w mu_w), so a frictionless scene
evaluates exactly the same expressions with a zero in them.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from . import _generated as gen
from ._generated import wall as _wall

NU_M = gen.NU_M
STATE_NAMES = gen.STATE_NAMES
COEFFICIENT_NAMES = gen.COEFFICIENT_NAMES
RADIAL_DISTRIBUTIONS = gen.RADIAL_DISTRIBUTIONS

#: Readings of B in (17): name -> what it means.
B_READINGS = {
    "linear": "B = pi (1 + (5/8) nu chi) / (12 sqrt 2)",
    "inverse": "B = pi (1 + 5/(8 nu chi)) / (12 sqrt 2)",
    "sqrt2_up": "B = pi (1 + (5/8) nu chi) sqrt 2 / 12",
}
#: What B multiplies in (1 + B l): d/sigma_0 as in (B15), or sigma/sigma_0 as in (16), (46).
B_LENGTHS = {"sigma": "sigma/sigma_0 (16), (46)", "d": "d/sigma_0 (B15), (B23)"}
#: Prefactor of G2: sigma_0/d (derived from eta = y/d), or sigma_0/sigma as printed in (46).
G2_PREFACTORS = {"sigma0_over_d": "sigma_0/d (derived)", "sigma0_over_sigma": "sigma_0/sigma (printed (46))"}
#: Factor of mu_w in the wall dissipation: 2 in (15), pi/2 in (B24).
WALL_FRICTION = {"paper": "2 mu_w, (15)", "appendix_b": "(pi/2) mu_w, (B24)"}


def _choice(field, value, allowed):
    if value not in allowed:
        raise ValueError(f"{field} = {value!r} is not valid; allowed: {', '.join(map(repr, allowed))}")


@dataclass(frozen=True)
class ModelOptions:
    """Which model a scene computes.

    Attributes
    ----------
    radial_distribution : {"ma_ahmadi", "carnahan_starling", "lun_savage"}
        chi(nu).  Default (6) of the paper.
    concentration_gradient_flux : bool
        Keep the concentration-gradient term of the energy flux (11).  The paper drops
        it (§4); default False.
    b_reading : {"linear", "inverse", "sqrt2_up"}
        Grouping of B = pi(1 + 5/8 nu chi)/12 sqrt 2 in (17).  Default "linear",
        B = pi(1 + (5/8) nu chi)/(12 sqrt 2), the literal reading, on the evidence of the
        paper's own cases: with it 26 of the 40 built-in scenes of figures 3-19 have a
        flowing steady state, with "inverse" 4 (validation/readings_solvability.py), and
        the paper computed them all.  The kinetic-theory argument of the derivation report
        (matching (B14) to the chi^-1 part of (10) gives B ~ 0.131/(nu chi) as nu -> 0)
        favours "inverse"; the authors evidently did not compute with it.
    b_length : {"sigma", "d"}
        What multiplies B in (1 + B l): sigma/sigma_0 as in (16), (46) (default), or
        d/sigma_0 as in (B15).  The derivation cannot decide; with "linear", "sigma" brings
        figure 10's dense state nearest the paper's (H, mean nu) = (14, 0.444)
        (validation/readings_vs_paper_pairs.py).
    g2_prefactor : {"sigma0_over_d", "sigma0_over_sigma"}
        sigma_0/d, which the scaling eta = y/d of (26) gives (default: the derivation
        decides), or the printed sigma_0/sigma of (46), which the paper's figure 10 pair
        suggests the authors computed with (see ``paper_evidence``).
    wall_friction : {"paper", "appendix_b"}
        2 mu_w as in (15) (default) or (pi/2) mu_w as in (B24).
    """

    radial_distribution: str = "ma_ahmadi"
    concentration_gradient_flux: bool = False
    b_reading: str = "linear"
    b_length: str = "sigma"
    g2_prefactor: str = "sigma0_over_d"
    wall_friction: str = "paper"

    def __post_init__(self):
        _choice("radial_distribution", self.radial_distribution, RADIAL_DISTRIBUTIONS)
        if not isinstance(self.concentration_gradient_flux, bool):
            raise ValueError(f"concentration_gradient_flux = {self.concentration_gradient_flux!r} "
                             "is not valid; allowed: true or false")
        _choice("b_reading", self.b_reading, tuple(B_READINGS))
        _choice("b_length", self.b_length, tuple(B_LENGTHS))
        _choice("g2_prefactor", self.g2_prefactor, tuple(G2_PREFACTORS))
        _choice("wall_friction", self.wall_friction, tuple(WALL_FRICTION))

    @classmethod
    def paper_evidence(cls, **changes) -> "ModelOptions":
        """The readings the paper's own results point to: every wall term as printed.

        b_reading "linear", b_length "sigma" (as the defaults) and G2's prefactor
        sigma_0/sigma as printed in (46): with it figure 10's dense steady state has
        H(1e-3) = 14.2 and mean nu 0.437 against the paper's (14, 0.444); with the derived
        sigma_0/d, (12.3, 0.504).  See validation/readings_vs_paper_pairs.py.
        """
        return cls(**{"b_reading": "linear", "b_length": "sigma", "g2_prefactor": "sigma0_over_sigma",
                      **changes})

    @property
    def variant(self) -> str:
        """Name of the generated module this model uses."""
        return self.radial_distribution + ("_cgflux" if self.concentration_gradient_flux else "")


def variant_module(model: ModelOptions | None = None):
    """The generated module for ``model`` (imported on first use only)."""
    model = model or ModelOptions()
    return importlib.import_module(f"{__package__}._generated.{model.variant}")


def nu_z_from_phi(phi):
    """nu and z = 1 - nu/nu_m from phi = ln(nu/(nu_m - nu)), without cancellation."""
    from scipy.special import expit
    phi = np.asarray(phi, dtype=float)
    return NU_M * expit(phi), expit(-phi)


def phi_from_nu(nu):
    """phi = ln(nu/(nu_m - nu)); nu must lie in (0, nu_m)."""
    nu = check_nu(nu)
    return np.log(nu) - np.log(NU_M - nu)


def check_nu(nu, name="nu"):
    """Return nu as an array, or raise ValueError if any value is outside (0, nu_m)."""
    a = np.asarray(nu, dtype=float)
    bad = ~((a > 0) & (a < NU_M))
    if np.any(bad):
        v = float(a[bad].flat[0]) if a.ndim else float(a)
        raise ValueError(f"{name} = {v!r} is outside the valid range (0, {NU_M}) (open interval; "
                         f"nu_m = {NU_M} is the packing limit of (6))")
    return a


def coefficients(nu, r, mu=0.0, model: ModelOptions | None = None) -> dict:
    """chi, F0..F3 (34)-(37) as derived, k3 = nu F0 F3, G = nu F0 and their nu-derivatives.

    Parameters
    ----------
    nu : array_like
        Solid volume fraction, in (0, nu_m) with nu_m = 0.644.
    r, mu : float
        Particle restitution coefficient and friction coefficient.
    model : ModelOptions, optional

    Returns
    -------
    dict
        Keys ``COEFFICIENT_NAMES``; arrays shaped like ``nu``.
    """
    a = check_nu(nu)
    z = 1.0 - a / NU_M
    vals = variant_module(model).coefficients(a, z, float(r), float(mu))
    return dict(zip(COEFFICIENT_NAMES, vals))


@dataclass(frozen=True)
class WallConstants:
    """Constants of the bumpy-wall conditions (43)-(50).

    ``G2(nu) = g2a + g2b B(nu)``, ``B(nu) = b0 (1 + b1 nu chi + b2/(nu chi))``.
    theta is in radians; all others dimensionless.
    """

    sin_theta: float
    theta: float
    G1: float
    C_w: float
    g2a: float
    g2b: float
    b0: float
    b1: float
    b2: float


def wall_constants(s_hat, d_hat, r_w, mu_w, model: ModelOptions | None = None) -> WallConstants:
    """Evaluate the derived wall constants for a wall geometry and the model's readings.

    Raises ValueError if sin(theta) = (1 + s_hat)/(1 + d_hat) exceeds 1 (the flow
    particle would fall through the gaps between wall spheres).
    """
    model = model or ModelOptions()
    if not (d_hat > 0):
        raise ValueError(f"d_hat = {d_hat!r} is not valid; allowed: d_hat > 0")
    if not (s_hat >= 0):
        raise ValueError(f"s_hat = {s_hat!r} is not valid; allowed: s_hat >= 0")
    st = (1.0 + s_hat) / (1.0 + d_hat)
    if st > 1.0:
        raise ValueError(f"s_hat = {s_hat!r} with d_hat = {d_hat!r} gives sin(theta) = (1 + s_hat)/(1 + d_hat) "
                         f"= {st:.6g} > 1; allowed: s_hat <= d_hat (a flow sphere must rest on the wall spheres)")
    f_w = gen.WALL_FRICTION[model.wall_friction]
    out = _wall.wall_constants(float(s_hat), float(d_hat), float(r_w), float(mu_w), f_w,
                               1.0 if model.g2_prefactor == "sigma0_over_d" else 0.0,
                               1.0 if model.b_length == "d" else 0.0)
    st, G1, C_w, g2a, g2b = (float(v) for v in out)
    b0, b1, b2 = gen.B_READINGS[model.b_reading]
    return WallConstants(sin_theta=st, theta=float(np.arcsin(st)), G1=G1, C_w=C_w,
                         g2a=g2a, g2b=g2b, b0=b0, b1=b1, b2=b2)


def B_of(nu, chi, wc: WallConstants):
    """B(nu) of (17) for the reading held in ``wc``."""
    nc = np.asarray(nu) * np.asarray(chi)
    return wc.b0 * (1.0 + wc.b1 * nc + wc.b2 / nc)
