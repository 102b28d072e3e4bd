"""Regression: fifteen converged states, dense and dilute, under every reading, are what they were.

``tests/data/reference_states.json`` holds the scalars of every flowing state the multiplicity
search found (tol 1e-10) for figures 9, 10 (every reading), 11 at alpha = 17 deg (printed,
holdup 12.75) and figure 10's parameters at holdups 3 and 12, computed by the code before the
speed work of the work-precision issue (commit dfeeb2e; script in the file's history).  A
refactor that changes the numerics of the model or the solver moves them; this test says by
how much.  Each state is re-solved here from the one start that reached it.

Three of them were flows when the file was written and are near-packed columns since the class
was added (at least a quarter of the holdup within 1 % of nu_m; ``NEAR_PACKED`` below names them
with the shares that class them).  Their numbers are unchanged: the class is a verdict on a
converged state, not a change of the numerics.
"""
import json
import re
from pathlib import Path

import pytest

from bvp_chute import BUILTIN, ModelOptions, SolverOptions
from bvp_chute.studies.multiplicity import find_all

REF = json.loads((Path(__file__).parent / "data" / "reference_states.json").read_text())
FIELDS = ("slip", "surface", "flow_rate", "wall_nu", "wall_w", "max_nu", "H2")
#: collocation at tol 1e-10 reproduces itself far below this; a change of the model moves it far above
RTOL = 1e-8
#: the reference states that are near_packed: id -> the share of the holdup within 1 % of nu_m
NEAR_PACKED = {"fig10-derived-m6.216-0.961": 0.36, "fig10-derived-m12-2.59": 0.71,
               "fig11_alpha17-printed_wall-m12.75-0.514": 0.78}


def _id(r):
    return f"{r['scene']}-{r['reading']}-m{r['holdup']:g}-{r['slip']:.3g}"


@pytest.mark.parametrize("ref", REF, ids=[_id(r) for r in REF])
def test_reference_state(ref):
    sc = BUILTIN[ref["scene"]].with_(model=ModelOptions.preset(ref["reading"]), height=None, holdup=ref["holdup"])
    nu_c, wf = map(float, re.match(r"nu_c=([\d.]+), w x ([\d.]+)", ref["start"]).groups())
    sols = [s for s in find_all(sc, SolverOptions(tol=1e-10, start_max_nodes=20000, attempt_seconds=1e6,
                                                     time_budget=1e6), nu_starts=(nu_c,),
                                w_factors=(wf,), method="starts") if s.status == "converged"]
    assert len(sols) == 1
    share = NEAR_PACKED.get(_id(ref))
    assert sols[0].verdict == ("flowing" if share is None else "near_packed")
    if share is not None:
        assert sols[0].admissibility.near_packed_shares[1e-2] == pytest.approx(share, abs=0.01)
    st = sols[0].state
    got = dict(slip=st.slip_velocity, surface=st.surface_velocity, flow_rate=st.flow_rate, wall_nu=st.wall_nu,
               wall_w=st.wall_w, max_nu=st.max_nu, H2=st.height[1e-2])
    for f in FIELDS:
        assert got[f] == pytest.approx(ref[f], rel=RTOL), f
