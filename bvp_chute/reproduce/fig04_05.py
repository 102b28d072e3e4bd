"""Figures 4 and 5: Johnson et al.'s glass beads on a smooth plate (alpha = 17 deg, H/d = 20 and 6, stated mean nu 0.641 and 0.547).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (4, 5)
main = group_main(FIGURES)
