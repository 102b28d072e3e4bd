"""Figures 14-16: frictional spheres at alpha = 42.75 deg, mu = mu_w varied, s_hat = 0 (14) and 0.4 (15); energy rates and flux of 15 (16).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (14, 15, 16)
main = group_main(FIGURES)
