"""Figures 9 and 10: Oyediran et al.'s frictionless spheres (alpha = 20.7 deg; dilute H/d = 23, mean nu 0.107 and dense H/d = 14, mean nu 0.444).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (9, 10)
main = group_main(FIGURES)
