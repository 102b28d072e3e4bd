"""The closures a scene can choose: the radial distribution chi(nu) and the energy-flux option.

Both lists come from the generated index (``bvp_chute._generated``), which lists what
``symbolic/closures.py`` defines: a new radial distribution needs no edit here.  The
generated modules are imported on first use only, so physics a scene leaves off costs
nothing.  This module also holds the change of variable phi = ln(nu/(nu_m - nu)) the solver
uses and the public ``coefficients`` function.
"""
from __future__ import annotations

import importlib
from functools import lru_cache

import numpy as np

from .. import _generated as gen
from .._generated import coefficients as _coefficients

NU_M = gen.NU_M
#: radial distribution -> where it comes from (generated index; see symbolic/closures.py)
RADIAL_DISTRIBUTIONS = dict(gen.RADIAL_DISTRIBUTIONS)
COEFFICIENT_NAMES = gen.COEFFICIENT_NAMES
STATE_NAMES = gen.STATE_NAMES


@lru_cache(maxsize=None)
def closure_module(radial_distribution: str):
    """The generated module ``chi_<radial_distribution>`` (chi0, chi1, chi2)."""
    if radial_distribution not in RADIAL_DISTRIBUTIONS:
        raise ValueError(f"radial_distribution = {radial_distribution!r} is not valid; allowed: "
                         f"{', '.join(map(repr, RADIAL_DISTRIBUTIONS))}")
    return importlib.import_module(f"{gen.__name__}.chi_{radial_distribution}")


def nu_z_from_phi(phi):
    """nu and z = 1 - nu/nu_m from phi = ln(nu/(nu_m - nu)), without cancellation."""
    phi = np.asarray(phi, dtype=float)
    return _coefficients.nu_z(phi)


def check_nu(nu, name="nu"):
    """Return nu as an array, or raise ValueError if any value is outside (0, nu_m)."""
    a = np.asarray(nu, dtype=float)
    bad = ~((a > 0) & (a < NU_M))
    if np.any(bad):
        v = float(a[bad].flat[0]) if a.ndim else float(a)
        raise ValueError(f"{name} = {v!r} is outside the valid range (0, {NU_M}) (open interval; "
                         f"nu_m = {NU_M} is the packing limit of (6))")
    return a


def phi_from_nu(nu):
    """phi = ln(nu/(nu_m - nu)); nu must lie in (0, nu_m)."""
    nu = check_nu(nu)
    return np.log(nu) - np.log(NU_M - nu)


def coefficients(nu, r, mu=0.0, model=None) -> dict:
    """chi, F0..F3 (34)-(37) as derived, k3 = nu F0 F3, G = nu F0 and their nu-derivatives.

    Parameters
    ----------
    nu : array_like
        Solid volume fraction, in (0, nu_m) with nu_m = 0.644.
    r, mu : float
        Particle restitution coefficient and friction coefficient.
    model : ModelOptions, optional
        Its ``radial_distribution`` picks the closure, its ``f0_collision``, ``f3_bracket`` and
        ``f3_coefficient`` the derived or printed forms of (34), (37) (the flux option does not
        enter F0..F3).

    Returns
    -------
    dict
        Keys ``COEFFICIENT_NAMES`` (``dchi_dnu``, ``d2G_dnu2`` and the concentration-gradient
        coefficient ``k_cg`` of (11) with ``dk_cg_dnu`` besides the above); arrays shaped like ``nu``.
    """
    rd = "ma_ahmadi" if model is None else model.radial_distribution
    bulk = BULK_DERIVED if model is None else tuple(model.form_parameters()[n] for n in BULK_PARAM_NAMES)
    a = check_nu(nu)
    return coefficient_dict(a, 1.0 - a / NU_M, float(r), float(mu), closure_module(rd), bulk)


#: the parameters of the generated coefficients besides (nu, z, r, mu): the bulk form switches
#: (``f0_mu``, ``f3_nu``, ``f3_rounded``), in the order the coefficient functions take them, and
#: their derived values
BULK_PARAM_NAMES = gen.BULK_PARAM_NAMES
_DERIVED = {param: values[gen.FORM_DEFAULTS[name]] for name, (param, values) in gen.FORM_SWITCHES.items()}
BULK_DERIVED = tuple(_DERIVED[n] for n in BULK_PARAM_NAMES)


def coefficient_dict(nu, z, r, mu, closure, bulk=BULK_DERIVED) -> dict:
    """The generated coefficients at (nu, z) with ``closure``, by name, each broadcast to nu's shape
    (the generated function returns what its arithmetic gives: a constant stays a scalar).

    ``bulk`` holds the numbers of the bulk form switches, ``BULK_PARAM_NAMES`` (0: derived,
    1: as (34), (37) print)."""
    shape = np.broadcast(nu, z).shape
    vals = _coefficients.coefficients(nu, z, r, mu, closure, *bulk)
    return {n: v if type(v) is np.ndarray and v.shape == shape and v.dtype == float
            else np.broadcast_to(np.asarray(v, dtype=float), shape) for n, v in zip(COEFFICIENT_NAMES, vals)}
