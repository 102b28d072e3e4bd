"""The public numeric layer: F-function limits, input validation, wall constants.

Expected values are written out here from the laws of §2 (equation numbers cited), not
taken from the derivation, so these tests check the derivation too.  With
c = (1 + r)(1 - r + 2 mu):

* (8), (30):        F0 = N/(nu w^2) = [2(1 + 4 nu chi) + c]/3
* (9), (10), (31):  F1 = 0.0853 f1,  f1 = 1/chi + 3.2 nu + 12.18 nu^2 chi
* (4), (5), (32):   F2 = eps/(N w) = 3.908 nu chi c / F0
* (11), (12), (33): F3 = (5/3) 0.0853 (1 + r^2) (1/chi + 4.8 nu + 12.12 nu^2 chi)/(nu F0)
  (K = -kappa k^1/2 dk/dy with k = dg w^2 gives the factor 2 x 5/6 = 5/3).
"""
from __future__ import annotations

import re

import numpy as np
import pytest

import bvp_chute
from bvp_chute import ModelOptions, coefficients, wall_constants
from bvp_chute.solve.problem import Problem

NU_M = 0.644
RD = ("ma_ahmadi", "carnahan_starling", "lun_savage")
RMU = [(1.0, 0.0), (0.9, 0.1), (0.6, 0.45)]


def c_of(r, mu):
    return (1 + r) * (1 - r + 2 * mu)


def F0_dilute(r, mu):
    """F0(0) from (8): chi -> 1 and 4 nu chi -> 0."""
    return (2 + c_of(r, mu)) / 3


def coeffs(nu, r, mu, rd="ma_ahmadi", cg=False):
    return coefficients(nu, r, mu, ModelOptions(radial_distribution=rd, concentration_gradient_flux=cg))


# ---------------------------------------------------------------------------
# dilute limit nu -> 0
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("cg", [False, True])
@pytest.mark.parametrize("rd", RD)
@pytest.mark.parametrize("r,mu", RMU)
def test_dilute_limits(rd, cg, r, mu):
    nu = 1e-8
    c = coeffs(nu, r, mu, rd, cg)
    F00 = F0_dilute(r, mu)
    rel = 1e-6      # every deviation is O(nu) = 1e-8 with O(1) constants
    assert c["chi"] == pytest.approx(1.0, rel=rel)
    assert c["F0"] == pytest.approx(F00, rel=rel)
    assert c["F1"] == pytest.approx(0.0853, rel=rel)                       # (9), (10): f1 -> 1/chi -> 1
    assert c["F2"] / nu == pytest.approx(3.908 * c_of(r, mu) / F00, rel=rel)  # F2 -> 0 linearly
    assert c["F3"] * nu == pytest.approx(5 / 3 * 0.0853 * (1 + r**2) / F00, rel=rel)
    assert c["k3"] == pytest.approx(5 / 3 * 0.0853 * (1 + r**2), rel=rel)   # k3 = nu F0 F3 stays finite
    assert c["G"] == pytest.approx(nu * F00, rel=rel)


@pytest.mark.parametrize("rd", RD)
def test_dilute_slopes(rd):
    """chi = 1 + 2.5 nu + ... for all three radial distributions; dF0/dnu(0) = 8/3 from (8)."""
    nu = 1e-6
    r, mu = 0.9, 0.1
    c = coeffs(nu, r, mu, rd)
    assert (c["chi"] - 1) / nu == pytest.approx(2.5, rel=1e-5)
    assert (c["F0"] - F0_dilute(r, mu)) / nu == pytest.approx(8 / 3, rel=1e-5)
    assert c["dF0_dnu"] == pytest.approx(8 / 3, rel=1e-5)
    assert c["dG_dnu"] == pytest.approx(F0_dilute(r, mu), rel=1e-5)


# ---------------------------------------------------------------------------
# packing limit nu -> nu_m
# ---------------------------------------------------------------------------
def _near_packing(gap):
    nu = NU_M * (1 - gap)
    return nu, 1 - nu / NU_M


@pytest.mark.parametrize("rd,exponent", [
    ("ma_ahmadi", -0.678),              # (6): [1 - (nu/nu_m)^3]^-0.678, 1 - (nu/nu_m)^3 ~ 3 (1 - nu/nu_m)
    ("lun_savage", -2.5 * 0.644),       # Lun & Savage (1986): (1 - nu/nu_m)^(-2.5 nu_m)
])
def test_packing_chi_exponent(rd, exponent):
    (nu1, z1), (nu2, z2) = _near_packing(1e-5), _near_packing(1e-7)
    chi1 = coeffs(nu1, 0.9, 0.1, rd)["chi"]
    chi2 = coeffs(nu2, 0.9, 0.1, rd)["chi"]
    slope = np.log(chi1 / chi2) / np.log(z1 / z2)
    assert slope == pytest.approx(exponent, abs=1e-4)


@pytest.mark.parametrize("rd", ["ma_ahmadi", "lun_savage"])
@pytest.mark.parametrize("r,mu", RMU)
def test_packing_F_limits(rd, r, mu):
    nu, _ = _near_packing(1e-7)
    c = coeffs(nu, r, mu, rd)
    assert c["chi"] > 1e4
    nc = nu * c["chi"]
    rel = 1e-4       # deviations are O(1/(nu chi)) < 1e-5 here
    assert c["F0"] / (8 / 3 * nc) == pytest.approx(1.0, rel=rel)                       # (8): 4 nu chi dominates
    assert c["F1"] / (0.0853 * 12.18 * nu * nc) == pytest.approx(1.0, rel=rel)         # (10): 12.18 nu^2 chi
    assert c["F2"] == pytest.approx(3.908 * c_of(r, mu) * 3 / 8, rel=rel)              # finite limit
    assert c["F3"] == pytest.approx(5 / 3 * 0.0853 * (1 + r**2) * 12.12 * 3 / 8, rel=rel)
    assert np.isfinite(c["F2"]) and np.isfinite(c["F3"])


def test_carnahan_starling_finite_at_packing():
    nu = NU_M * (1 - 1e-12)
    c = coeffs(nu, 0.9, 0.1, "carnahan_starling")
    chi_cs = (1 - NU_M / 2) / (1 - NU_M) ** 3
    assert c["chi"] == pytest.approx(chi_cs, rel=1e-9)
    assert c["F0"] == pytest.approx((2 * (1 + 4 * NU_M * chi_cs) + c_of(0.9, 0.1)) / 3, rel=1e-9)
    for k, v in c.items():
        assert np.isfinite(v) and abs(v) < 1e6, f"{k} = {v} at nu -> nu_m"


def test_coefficients_shape_and_derived_forms():
    """Array input keeps its shape; the four F's equal the forms (34)-(37) of the docstring."""
    nu = np.array([[0.01, 0.2], [0.4, 0.6]])
    r, mu = 0.8, 0.2
    c = coeffs(nu, r, mu)
    assert set(c) == set(bvp_chute.model.COEFFICIENT_NAMES)
    for v in c.values():
        assert np.shape(v) == nu.shape
    z = 1 - nu / NU_M
    chi = (1 + 2.5 * nu + 4.59 * nu**2 + 4.52 * nu**3) / (1 - (nu / NU_M) ** 3) ** 0.678    # (6)
    F0 = (2 * (1 + 4 * nu * chi) + c_of(r, mu)) / 3
    np.testing.assert_allclose(c["chi"], chi, rtol=1e-13)
    np.testing.assert_allclose(c["F0"], F0, rtol=1e-13)
    np.testing.assert_allclose(c["F1"], 0.0853 * (1 / chi + 3.2 * nu + 12.18 * nu**2 * chi), rtol=1e-13)
    np.testing.assert_allclose(c["F2"], 3.908 * nu * chi * c_of(r, mu) / F0, rtol=1e-13)
    np.testing.assert_allclose(
        c["F3"], 5 / 3 * 0.0853 * (1 + r**2) * (1 / chi + 4.8 * nu + 12.12 * nu**2 * chi) / (nu * F0), rtol=1e-13)
    assert np.all(z > 0)


# ---------------------------------------------------------------------------
# rejection of bad input
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("bad,offender", [
    (0.0, 0.0), (0.644, 0.644), (-0.1, -0.1), (0.7, 0.7), ([0.1, 0.7], 0.7), (float("nan"), None),
])
def test_coefficients_reject_nu_outside_range(bad, offender):
    with pytest.raises(ValueError) as exc:
        coefficients(bad, 0.9, 0.1)
    msg = str(exc.value)
    assert re.search(r"\bnu\b", msg), msg
    assert "(0, 0.644)" in msg, msg
    if offender is not None:
        # the offending value is named next to 'nu' (not only as part of the range)
        assert re.search(rf"\bnu\b\s*=\s*{re.escape(repr(float(offender)))}", msg), msg


def test_coefficients_accept_inside_range():
    c = coefficients([1e-6, 0.3, 0.6439], 0.9, 0.1)
    assert all(np.all(np.isfinite(v)) for v in c.values())


@pytest.mark.parametrize("field,value", [
    ("radial_distribution", "percus_yevick"),
    ("concentration_gradient_flux", "yes"),
    ("concentration_gradient_flux", 1),
    ("b_reading", "quadratic"),
    ("b_length", "sigma0"),
    ("g2_prefactor", "one"),
    ("wall_friction", "none"),
])
def test_model_options_reject_bad_values(field, value):
    with pytest.raises(ValueError) as exc:
        ModelOptions(**{field: value})
    msg = str(exc.value)
    assert field in msg, msg
    assert repr(value) in msg, msg


def test_model_options_variant_names():
    assert ModelOptions().variant == "ma_ahmadi"
    assert ModelOptions(radial_distribution="lun_savage", concentration_gradient_flux=True).variant == \
        "lun_savage_cgflux"
    for rd in RD:
        assert bvp_chute.model.closure_module(rd).NAME == rd
    for cg in (False, True):      # one generated system; the flux option is its parameter cg_flux
        sc = bvp_chute.BUILTIN["fig9"].with_(model=ModelOptions(concentration_gradient_flux=cg))
        assert Problem.from_scene(sc).params.cg_flux == float(cg)


# ---------------------------------------------------------------------------
# wall constants
# ---------------------------------------------------------------------------
def test_wall_constants_reject_particle_falling_through():
    with pytest.raises(ValueError) as exc:
        wall_constants(1.2, 1.0, 0.9, 0.1)
    msg = str(exc.value)
    assert "s_hat" in msg and "d_hat" in msg, msg
    assert "1.2" in msg and "1.0" in msg, msg


@pytest.mark.parametrize("kw", [dict(s_hat=-0.1, d_hat=1.0), dict(s_hat=0.1, d_hat=0.0)])
def test_wall_constants_reject_bad_geometry(kw):
    with pytest.raises(ValueError) as exc:
        wall_constants(kw["s_hat"], kw["d_hat"], 0.9, 0.1)
    bad = "s_hat" if kw["s_hat"] < 0 else "d_hat"
    assert bad in str(exc.value)


def _printed_wall(s_hat, d_hat, r_w, mu_w, f_w, L0, ell, B):
    """(45), (46), (48) with sin(theta) = (1 + s_hat)/(1 + d_hat) (the geometry of figure 1).

    L0 is G2's prefactor (sigma_0/sigma printed, sigma_0/d derived), ell the length ratio
    beside B (sigma/sigma_0 printed, d/sigma_0 in (B15)); f_w the factor of mu_w in (15).
    """
    st = (1 + s_hat) / (1 + d_hat)
    ct = np.sqrt(1 - st**2)
    grp = 2 * (1 - ct) / st**2 - ct
    G1 = 4 / (3 * np.sqrt(3 * np.pi)) * grp
    G2 = 2 / np.sqrt(3 * np.pi) * L0 * (0.5 * (1 + ell * B) * st**2 - 2 / 3 * grp)
    C_w = 8 / (3 * np.sqrt(3 * np.pi)) * (1 - r_w + f_w * mu_w) * (1 - ct) / st**2
    return st, G1, G2, C_w


@pytest.mark.parametrize("g2_prefactor", ["sigma0_over_d", "sigma0_over_sigma"])
@pytest.mark.parametrize("b_length", ["d", "sigma"])
@pytest.mark.parametrize("wall_friction", ["paper", "appendix_b"])
def test_wall_constants_values(g2_prefactor, b_length, wall_friction):
    s_hat, d_hat, r_w, mu_w = 0.4, 1.0, 0.9, 0.1
    m = ModelOptions(g2_prefactor=g2_prefactor, b_length=b_length, wall_friction=wall_friction)
    wc = wall_constants(s_hat, d_hat, r_w, mu_w, m)
    assert wc.sin_theta == pytest.approx(0.7, rel=1e-15)
    assert wc.theta == pytest.approx(np.arcsin(0.7), rel=1e-15)
    L0 = (1 + d_hat) / (2 * d_hat) if g2_prefactor == "sigma0_over_d" else (1 + d_hat) / 2
    ell = 2 * d_hat / (1 + d_hat) if b_length == "d" else 2 / (1 + d_hat)
    f_w = 2.0 if wall_friction == "paper" else np.pi / 2
    for B in (0.0, 0.3, 2.0):
        st, G1, G2, C_w = _printed_wall(s_hat, d_hat, r_w, mu_w, f_w, L0, ell, B)
        assert wc.G1 == pytest.approx(G1, rel=1e-12)
        assert wc.C_w == pytest.approx(C_w, rel=1e-12)
        assert wc.g2a + wc.g2b * B == pytest.approx(G2, rel=1e-12, abs=1e-14)


@pytest.mark.parametrize("s_hat,d_hat", [(0.0, 0.5), (0.3, 1.7), (1.0, 1.0)])
def test_wall_sin_theta(s_hat, d_hat):
    wc = wall_constants(s_hat, d_hat, 0.9, 0.1)
    assert wc.sin_theta == pytest.approx((1 + s_hat) / (1 + d_hat), rel=1e-15)
    assert np.isfinite([wc.G1, wc.C_w, wc.g2a, wc.g2b]).all()


@pytest.mark.parametrize("reading,b0,b1,b2", [
    ("inverse", np.pi / (12 * np.sqrt(2)), 0.0, 5 / 8),
    ("linear", np.pi / (12 * np.sqrt(2)), 5 / 8, 0.0),
    ("sqrt2_up", np.pi * np.sqrt(2) / 12, 5 / 8, 0.0),
])
def test_B_readings(reading, b0, b1, b2):
    wc = wall_constants(0.4, 1.0, 0.9, 0.1, ModelOptions(b_reading=reading))
    assert (wc.b0, wc.b1, wc.b2) == pytest.approx((b0, b1, b2), rel=1e-15)
    nu, chi = 0.3, 2.0
    assert bvp_chute.model.B_of(nu, chi, wc) == pytest.approx(b0 * (1 + b1 * nu * chi + b2 / (nu * chi)), rel=1e-15)
