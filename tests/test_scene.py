"""Invalid scenes and options are rejected up front, naming the field, value and range."""
import pytest

from bvp_chute import ModelOptions, Scene, SolverOptions

OK = dict(alpha_deg=20.7, r=0.8, r_w=0.95, s_hat=0.414, d_hat=0.5, holdup=2.5)

BAD = [
    ("alpha_deg", 0.0, "0 < alpha_deg < 90"), ("alpha_deg", 90.0, "0 < alpha_deg < 90"),
    ("alpha_deg", "steep", "a number"), ("r", 0.0, "0 < r <= 1"), ("r", 1.2, "0 < r <= 1"),
    ("r_w", -0.1, "0 < r_w <= 1"), ("mu", -0.1, "mu >= 0"), ("mu_w", -1.0, "mu_w >= 0"),
    ("s_hat", -0.1, "s_hat >= 0"), ("d_hat", 0.0, "d_hat > 0"), ("s_hat", 0.6, "sin(theta)"),
    ("holdup", 0.0, "holdup > 0"), ("holdup", -3.0, "holdup > 0"),
    ("surface_nu", 0.0, "0 < surface_nu < 0.644"), ("surface_nu", 0.7, "0 < surface_nu < 0.644"),
    ("mu", float("nan"), "finite"),
]


@pytest.mark.parametrize("field,value,allowed", BAD)
def test_invalid_scene_field(field, value, allowed):
    with pytest.raises(ValueError) as e:
        Scene(**{**OK, field: value})
    msg = str(e.value)
    assert field in msg and allowed in msg and repr(value) in msg


def test_holdup_xor_height():
    with pytest.raises(ValueError, match="exactly one"):
        Scene(**{**OK, "height": 10.0})
    with pytest.raises(ValueError, match="exactly one"):
        Scene(**{**OK, "holdup": None})
    with pytest.raises(ValueError, match="height"):
        Scene(**{**OK, "holdup": None, "height": -1.0})


def test_friction_above_half_warns():
    with pytest.warns(UserWarning, match="mu = 0.6"):
        Scene(**{**OK, "mu": 0.6})


@pytest.mark.parametrize("field,value", [("formulation", "eta"), ("tol", 0.0), ("tol", 1.0),
                                          ("max_nodes", 10), ("x_top", 1.0), ("jacobian", "numeric"),
                                          ("guesses", ("lukewarm",)), ("guesses", ())])
def test_invalid_solver_option(field, value):
    with pytest.raises(ValueError) as e:
        SolverOptions(**{field: value})
    assert field in str(e.value)


@pytest.mark.parametrize("field,value", [("radial_distribution", "hard_sphere"), ("b_reading", "x"),
                                          ("b_length", "D"), ("g2_prefactor", "1"), ("wall_friction", "none"),
                                          ("concentration_gradient_flux", "yes")])
def test_invalid_model_option(field, value):
    with pytest.raises(ValueError) as e:
        ModelOptions(**{field: value})
    assert field in str(e.value) and repr(value) in str(e.value)
