"""Pseudo-arclength continuation: through the fold of figure 9's branch in alpha.

Figure 9's parameters have a dense and a dilute flowing state under the ``printed``
reading (under ``derived`` only the dilute one), joined by one branch with a fold in alpha;
these tests use ``printed`` for that reason.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

from bvp_chute import ModelOptions, SolverOptions, solve
from bvp_chute.studies.branch import follow
from bvp_chute.solve.continuation import continue_in
from bvp_chute.model.scenes import BUILTIN

OPT = SolverOptions(continuation=False)
PRINTED = ModelOptions(reading="printed_wall")
FIG9 = BUILTIN["fig9"].with_(model=PRINTED)


@pytest.fixture(scope="module")
def starts():
    return {g: solve(FIG9, OPT, guess=g) for g in ("dense", "dilute")}


@pytest.fixture(scope="module")
def branches(starts):
    return {g: follow(s, "alpha_deg", 19.0, 23.0, first_step=-0.1, max_points=18, options=OPT)
            for g, s in starts.items()}


def test_fold_found_from_both_sides(branches):
    """Down in alpha from the dense and from the dilute state: the same fold, where lambda turns."""
    fd, fu = branches["dense"].folds, branches["dilute"].folds
    assert len(fd) == 1 and len(fu) == 1
    vd, vu = fd[0]["value"], fu[0]["value"]
    assert abs(vd - vu) <= fd[0]["accuracy"] + fu[0]["accuracy"] + 1e-3
    # past the fold each branch comes back up in alpha, on the other kind of state
    for g, br in branches.items():
        k = fd[0]["index"] if g == "dense" else fu[0]["index"]
        vals = [p.value for p in br.points]
        assert np.all(np.diff(vals[: k + 1]) < 0) and np.all(np.diff(vals[k + 1:]) > 0)
    # the dense side turns into lower-density states, the dilute side into denser ones
    assert branches["dense"].points[-1].solution.state.max_nu < branches["dense"].points[0].solution.state.max_nu
    assert branches["dilute"].points[-1].solution.state.max_nu > branches["dilute"].points[0].solution.state.max_nu


@pytest.mark.slow
@pytest.mark.parametrize("guess", ["dense", "dilute"])
def test_natural_sweep_ends_at_the_fold(starts, branches, guess):
    """Natural-parameter continuation (steps halving on failure) cannot pass the fold."""
    fold = branches["dense"].folds[0]["value"]
    end, steps = continue_in(starts[guess], "alpha_deg", 19.0, OPT, max_steps=24, first_step=-0.2)
    reached = end.scene.alpha_deg
    assert end.success and reached > fold - 2e-3        # never below the fold
    # and it gets close to it: 24 steps that halve on failure resolve the fold to ~0.1 here
    assert reached - fold < 0.1


def test_branch_points_satisfy_the_balances(branches):
    for br in branches.values():
        for p in br.points:
            s = p.solution
            assert s.status == "converged" and abs(s.scene.alpha_deg - p.value) < 1e-12
            st = s.state
            assert max(st.mass_balance_error, st.momentum_balance_error, st.energy_balance_error) < 1e-8
            # a point is a success exactly when it is a flow
            assert s.success == (s.verdict == "flowing")


@pytest.mark.slow          # 20 s: the branch command end to end (the branch library is tested above, fast)
def test_chute_branch_writes_csv_and_plot(tmp_path):
    p = subprocess.run([sys.executable, "-m", "bvp_chute", "branch", "fig9", "--param", "alpha_deg",
                        "--range", "19:23", "--guess", "dense", "--max-points", "30", "--out", "b",
                        "--reading", "printed_wall"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "fold at alpha_deg = 19.66" in p.stdout and "on a flowing part" in p.stdout
    rows = (tmp_path / "b" / "branch.csv").read_text().splitlines()
    head = rows[0].split(",")
    assert head[:2] == ["arclength", "alpha_deg"] and head[-2:] == ["fold", "class"]
    arc = [float(r.split(",")[0]) for r in rows[1:]]
    assert arc == sorted(arc)                                   # rows in arclength order
    assert sum(r.split(",")[-2] == "1" for r in rows[1:]) == 1  # the refined fold point, as a row
    assert {r.split(",")[-1] for r in rows[1:]} <= {"flowing", "plug", "nonphysical"}
    assert (tmp_path / "b" / "branch.png").read_bytes()[:4] == b"\x89PNG"
    bad = subprocess.run([sys.executable, "-m", "bvp_chute", "branch", "fig9", "--param", "alpha_deg",
                          "--range", "21:23"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--range" in bad.stderr and "alpha_deg = 20.7" in bad.stderr


@pytest.mark.slow          # 4 s: a 24-start search (searches on figure 9 run fast in test_budgets.py, test_reproduce.py)
def test_multiplicity_search_finds_three_states_for_figure_11():
    """Figure 11's parameters at alpha = 17 deg, holdup 10, printed_wall reading: three distinct
    converged states: the slowest a near-packed column (59 % of its holdup within 1 % of nu_m), one
    flow, and the fastest with u_w < 0, nonphysical."""
    from bvp_chute.studies.multiplicity import find_all
    sc = BUILTIN["fig11_alpha17"].with_(height=None, holdup=10.0, model=PRINTED)
    sols = find_all(sc)
    assert len(sols) == 3
    by_flow = sorted(sols, key=lambda s: s.state.flow_rate)
    flows = [s.state.flow_rate for s in by_flow]
    assert flows[0] * 2 < flows[1] and flows[1] * 2 < flows[2]      # far apart: not one state twice
    assert [s.verdict for s in by_flow] == ["near_packed", "flowing", "nonphysical"]
    assert by_flow[0].admissibility.near_packed_shares[1e-2] == pytest.approx(0.588, abs=0.01)
    assert by_flow[2].state.slip_velocity < 0 and not by_flow[2].success
    assert math.isnan(by_flow[2].slip_velocity)                      # no flow numbers on a rejected state
    for s in sols:
        st = s.state
        assert max(st.mass_balance_error, st.momentum_balance_error, st.energy_balance_error) < 1e-8


@pytest.mark.slow          # 5 s: `solve --all` end to end is tested fast in test_plots.py
def test_chute_solve_all_writes_each_state(tmp_path):
    p = subprocess.run([sys.executable, "-m", "bvp_chute", "solve", "fig9", "--all", "--out", "a",
                        "--reading", "printed_wall"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "2 distinct flowing steady state(s)" in p.stdout
    for k in (1, 2):
        d = tmp_path / "a" / f"state_{k}"
        assert (d / "profile.csv").exists() and (d / "summary.json").exists() and (d / "profile.png").exists()


def test_branch_stops_cleanly_at_the_edge_of_valid_scenes(starts):
    """s_hat <= d_hat = 0.5 (sin theta <= 1): the predictor may step outside; no exception."""
    s10 = solve(BUILTIN["fig10"].with_(model=PRINTED), OPT, guess="dense")
    br = follow(s10, "s_hat", 0.2, 0.5, first_step=0.03, max_points=8, options=OPT)
    assert br.points and all(0.2 <= p.value <= 0.5 for p in br.points)
    assert br.stop_reason
