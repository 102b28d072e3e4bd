"""Figure 6: Walton's frictional spheres on a frictional 17 deg incline (H/d = 9).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (6,)
main = group_main(FIGURES)
