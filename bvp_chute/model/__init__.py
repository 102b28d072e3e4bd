"""The model layer: closures, readings, the wall constants, the scene.  No solving here.

Imports only ``bvp_chute._generated`` and ``bvp_chute.spec``.
"""
from .closures import (COEFFICIENT_NAMES, NU_M, RADIAL_DISTRIBUTIONS, STATE_NAMES, check_nu, closure_module,
                       coefficient_dict, coefficients, nu_z_from_phi, phi_from_nu)
from .readings import (DEFAULT_READING, FORM_SWITCHES, MEANINGS, READINGS, SOLIDUS_RULE, SWITCHES, UNREADABLE_MISPRINTS,
                       ModelOptions, Reading)
from .scene import CONTINUABLE, FIELDS, Scene
from .wall import B_of, WallConstants, check_geometry, sin_theta, wall_constants

__all__ = ["B_of", "COEFFICIENT_NAMES", "CONTINUABLE", "DEFAULT_READING", "FIELDS", "FORM_SWITCHES", "MEANINGS", "ModelOptions",
           "NU_M", "RADIAL_DISTRIBUTIONS", "READINGS", "Reading", "SOLIDUS_RULE", "STATE_NAMES", "SWITCHES", "Scene",
           "UNREADABLE_MISPRINTS", "WallConstants", "check_geometry", "check_nu", "closure_module", "coefficient_dict",
           "coefficients", "nu_z_from_phi", "phi_from_nu", "sin_theta", "wall_constants"]
