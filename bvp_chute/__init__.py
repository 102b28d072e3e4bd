"""bvp_chute: steady granular flow down a bumpy inclined chute.

The kinetic-theory model of Cao, Ahmadi & Massoudi (J. Fluid Mech. 1996), derived
symbolically in ``symbolic/`` (which generates ``bvp_chute._generated``) and solved
here as a boundary-value problem.
"""
from .model import ModelOptions, coefficients, wall_constants
from .scene import Scene
from .solver import SolverOptions, solve
from .solution import Solution
from .scenefile import load_scene

__all__ = ["ModelOptions", "Scene", "Solution", "SolverOptions", "coefficients", "load_scene", "solve", "wall_constants"]
__version__ = "0.1.0"
