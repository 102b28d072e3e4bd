"""Figures 11-13: frictionless spheres on a bumpy wall at three inclinations: profiles (11), stresses (12), energy rates and flux (13).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (11, 12, 13)
main = group_main(FIGURES)
