"""Figure 3: Drake & Shreve's rough-wall flows of frictional spheres (alpha = 42.75 deg, s_hat = 0, 0.2, 0.4).

``main(outdir, reading)`` solves the caption's cases under each preset (or the one named),
finds every steady state (the census), classifies each, draws the figure in the
paper's layout and writes its data; see :mod:`bvp_chute.reproduce.run`.
"""
from __future__ import annotations

from .run import group_main

FIGURES = (3,)
main = group_main(FIGURES)
