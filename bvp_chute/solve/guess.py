"""Initial guesses built from the physics of the layer.

A guess fixes a temperature scale w0 from a chosen wall volume fraction nu_c,
w0^2 = N0/(nu_c F0(nu_c)), and takes w uniform at w0.  Then (30) with the exact
overburden N(x) = N0 e^{-x} gives nu(x) from nu F0(nu) = N/w0^2: dense at the wall, an
exponential atmosphere above (nu -> 0 as N -> 0), which is the structure of every
steady solution.  eta(x) and u(x) follow by quadrature of the model's own rates, the
slip from the wall condition (49).  q = K/N starts at zero.

``GUESSES`` names a family of physically different starts: different starts can
converge to different steady states (the model has several for some parameters).
"""
from __future__ import annotations

import numpy as np

from ..model import NU_M
from .options import GUESS_NAMES
from .problem import Problem

#: name -> (wall volume fraction nu_c, factor on the temperature scale w0)
GUESSES = {
    "intermediate": (0.30, 1.0),
    "dense": (0.55, 1.0),
    "dilute": (0.05, 1.0),
    "dense_cold": (0.60, 0.3),
    "dilute_hot": (0.05, 3.0),
}
if set(GUESSES) != set(GUESS_NAMES):            # options.GUESS_NAMES is the list the options allow
    raise ImportError(f"GUESSES {sorted(GUESSES)} differ from GUESS_NAMES {sorted(GUESS_NAMES)}")


def overburden_guess(P: Problem, x: np.ndarray, nu_c: float, w_factor: float = 1.0) -> np.ndarray:
    """States (eta, u, phi, q) on the mesh x for the overburden formulation."""
    phi_c = np.log(nu_c / (NU_M - nu_c))
    _, _, c = P.coefficients(phi_c)
    w0 = np.sqrt(P.N0 / c["G"]) * w_factor
    N = P.N0 * np.exp(-x)
    # above x ~ 40 (dilute_hot; a little higher for the other starts) the atmosphere's target falls below
    # G(phi = -45), and x_top may be up to 200: the guess takes nu(-45) ~ 2e-20 there, as good as zero
    phi = P.phi_for_G(N / w0**2, outside="end")
    y = np.zeros((4, x.size))
    y[2] = phi
    f = P.functions("overburden")[0](x, y)
    from scipy.integrate import cumulative_trapezoid     # here, not at import: a census imports no SciPy
    y[0] = cumulative_trapezoid(f[0], x, initial=0.0)
    slip = P.slip_phi(phi[0], P.w_from(P.N0, phi[0]))     # (49) at the start's wall state
    y[1] = slip + cumulative_trapezoid(f[1], x, initial=0.0)
    return y


def height_from_overburden(P: Problem, x: np.ndarray, y: np.ndarray, eta_nodes: np.ndarray) -> np.ndarray:
    """Map overburden states (eta, u, phi, q)(x) onto height states (psi, u, phi, q)(eta)."""
    eta = y[0]
    out = np.empty((4, eta_nodes.size))
    out[0] = np.log(P.N0) - np.interp(eta_nodes, eta, x)
    for i in (1, 2, 3):
        out[i] = np.interp(eta_nodes, eta, y[i])
    return out
