"""Figures 7 and 8: Campbell & Brennen's frictionless disks (alpha = 30 deg; r = 0.6, H/d = 25 and r = 0.8, H/d = 30).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (7, 8)
main = group_main(FIGURES)
