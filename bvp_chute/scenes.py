"""Built-in scenes: the paper's cases, from the figure captions of §6.

Where the paper states a mean volume fraction (figures 4, 5, 9, 10) the holdup is
nu_bar * H/d; elsewhere only H/d is stated, so the scene asks for that height with
surface_nu = 1e-3 (the paper does not say at which nu its H was taken; see the
validation report).  Caption values are used where caption and text differ (figure 3:
caption mu = 0.41, text 0.4; figure 4: caption r = 0.9, text 0.91).
"""
from __future__ import annotations

from .scene import Scene

_FIG9 = dict(alpha_deg=20.7, r=0.8, r_w=0.95, mu=0.0, mu_w=0.0, s_hat=0.414, d_hat=0.5)
_JOHNSON = dict(alpha_deg=17.0, r=0.9, r_w=0.9, mu=0.45, mu_w=0.45, s_hat=0.0, d_hat=10.0)
_DRAKE = dict(alpha_deg=42.75, r=0.84, r_w=0.84, mu=0.41, mu_w=0.41, d_hat=1.0)


def _builtin():
    s = {}
    s["fig9"] = Scene(**_FIG9, holdup=0.107 * 23.0, name="fig9")
    s["fig10"] = Scene(**_FIG9, holdup=0.444 * 14.0, name="fig10")
    s["fig4"] = Scene(**_JOHNSON, holdup=0.641 * 20.0, name="fig4")
    s["fig5"] = Scene(**_JOHNSON, holdup=0.547 * 6.0, name="fig5")
    for sh in (0.0, 0.2, 0.4):
        n = f"fig3_s{sh:g}"
        s[n] = Scene(**_DRAKE, s_hat=sh, height=16.0, surface_nu=1e-3, name=n)
    return s


BUILTIN = _builtin()
#: The scene the README's main command solves.
DEFAULT = "fig9"


def builtin(name: str) -> Scene:
    """A built-in scene by name."""
    if name not in BUILTIN:
        raise ValueError(f"scene = {name!r} is not a built-in scene; allowed: {', '.join(sorted(BUILTIN))}")
    return BUILTIN[name]
