"""The one style of every picture: a Figure on an Agg canvas of its own, a light grid, small tick
labels, the grey of states that are not flows.

NumPy and matplotlib only (no other module of the package), so that a painter process
(:mod:`bvp_chute.io.painter`) can draw with it without importing the package.
"""
from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: resolution of every saved picture
DPI = 130
#: the colour of converged states that are not flows (and of static ones in the census)
GREY = "0.55"


def new_figure(**kw) -> Figure:
    """A matplotlib Figure on an Agg canvas of its own (no pyplot, no global state)."""
    fig = Figure(**kw)
    FigureCanvasAgg(fig)
    return fig


def style_axes(ax):
    """The one style of every picture: a light grid, small tick labels."""
    ax.grid(alpha=0.25, lw=0.6)
    ax.tick_params(labelsize=8)


__all__ = ["DPI", "GREY", "new_figure", "style_axes"]
