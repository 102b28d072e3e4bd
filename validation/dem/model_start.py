"""The model state a DEM run starts from (``run_case.py --start``): its profiles as JSON.

    python validation/dem/model_start.py CASE --reading R [--state dense|dilute] --out FILE

``CASE`` is a key of ``cases.BASE_CASES`` (its inclination fixed by the case, or ``--alpha``).
The model scene is the DEM's: its alpha, r, r_w, the wall's s_hat and d_hat, and the holdup of
the DEM's particle count. Every steady state at that holdup comes from the census
(:func:`bvp_chute.reproduce.states.solve_case`); ``dense`` takes the one of largest max nu,
``dilute`` the one of smallest. The JSON holds ``eta`` (from the wall, the DEM's eta = 0 at
the wall tops), ``nu``, ``u``, ``w``, the state's scalars and stability, and ``label``
(``<reading>_<state>``), which names the run (``..._from_<label>``).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
for p in (str(ROOT), str(HERE)):
    if p not in sys.path:
        sys.path.insert(0, p)

from bvp_chute import ModelOptions, Scene  # noqa: E402
from bvp_chute.reproduce.states import solve_case  # noqa: E402
from cases import make_case  # noqa: E402


def case_scene(c: dict, reading: str) -> Scene:
    """The model scene of a DEM case dict (``cases.make_case``) under ``reading``."""
    return Scene(alpha_deg=c["alpha_deg"], r=c["r"], r_w=c["r_w"], mu=c["mu"], mu_w=c["mu_w"],
                 s_hat=c["s_hat"], d_hat=c["d_hat"], holdup=c["holdup"], model=ModelOptions.preset(reading),
                 name=f"dem_{c['name']}")


def model_start(c: dict, reading: str, which: str = "dense") -> dict:
    """The start JSON (module docstring) of case ``c`` under ``reading``; raises ValueError when the
    census finds no flowing state there."""
    res = solve_case(case_scene(c, reading), reading, extras=False)
    states = [r for r in res.states if r.verdict in ("flowing", "near_packed") and "eta" in (r.profile or {})]
    if not states:
        raise ValueError(f"{c['name']} under {reading}: no flowing state at holdup {c['holdup']:.6g} "
                         f"({res.note})")
    states.sort(key=lambda r: r.max_nu)
    r = states[-1] if which == "dense" else states[0]
    pr = r.profile
    return dict(label=f"{reading}_{which}", case=c["name"], reading=reading, state=which, verdict=r.verdict,
                holdup=r.holdup, slip_velocity=r.slip_velocity, surface_velocity=r.surface_velocity,
                height=r.height["0.01"], max_nu=r.max_nu, stability=r.stability,
                n_states=len(res.states), eta=list(pr["eta"]), nu=list(pr["nu"]), u=list(pr["u"]),
                w=list(pr["w"]))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("case")
    p.add_argument("--alpha", type=float, default=None)
    p.add_argument("--reading", required=True)
    p.add_argument("--state", choices=("dense", "dilute"), default="dense")
    p.add_argument("--out", required=True, type=Path)
    args = p.parse_args(argv)
    c = make_case(args.case, args.alpha)
    doc = model_start(c, args.reading, args.state)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1))
    print(f"{args.out}: {doc['label']} of {c['name']}: slip {doc['slip_velocity']:.4g}, H {doc['height']:.4g}, "
          f"max nu {doc['max_nu']:.4g}, {doc['verdict']}, stable {doc['stability'].get('stable')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
