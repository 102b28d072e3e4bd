"""Linear stability of the census states (bvp_chute.studies.stability) and ``chute stability``.

Physics checked: the growth rates converge with the grid (1e-6 across two refinements); figures
9-10's scene at its fig10 holdup has a stable dilute state and an unstable dense one; at a fold in
holdup one real eigenvalue crosses zero (exchange of stability): the two states that meet there
differ by one unstable eigenvalue and their growth rates vanish like the square root of the distance
to the fold; every grid eigenvalue that does not converge lies in the free surface's continuum.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bvp_chute.model import scenes
from bvp_chute.solve.census import census
from bvp_chute.studies.stability import StabilityOptions, census_stability, local_relaxation, state_stability


@pytest.fixture(scope="module")
def fig10_pairs():
    return census_stability(census(scenes.builtin("fig10")))


def test_fig10_dilute_state_is_stable_and_dense_state_unstable(fig10_pairs):
    (dil, s_dil), (den, s_den) = fig10_pairs
    assert dil.verdict == "flowing" and den.max_nu > 0.6
    for sb in (s_dil, s_den):
        assert sb.status == "converged", sb.message
        # the leading eigenvalue agrees to 1e-6 across the last two refinements (and the first two)
        g = [row[1] for row in sb.by_mesh]
        assert abs(g[-1] - g[-2]) <= 1e-6 * abs(g[-1]) and abs(g[-2] - g[-3]) <= 1e-6 * abs(g[-1])
        assert sb.leading.eigenvalue.imag == 0.0
        assert sb.slip_difference < 1e-7
    assert s_dil.stable is True and s_dil.unstable_eigenvalues == 0 and s_dil.growth_rate < 0
    assert s_den.stable is False and s_den.unstable_eigenvalues == 1 and s_den.growth_rate > 0


def test_continuum_is_the_local_relaxation_range(fig10_pairs):
    """s_loc = -(3/4) nu G' w/F1 is <= 0 everywhere and -> 0 at the free surface; the continuum's upper
    end is 0 to round-off and its lower end is the densest level's rate."""
    for _, sb in fig10_pairs:
        lo, hi = sb.essential_spectrum
        assert lo < -1.0 and abs(hi) < 1e-15
        assert sb.growth_rate > lo


def test_eigenvalues_that_move_with_the_grid_are_the_continuum():
    """On two grids the eigenvalues near 0 that are not common to both sit near s_loc of the nodes
    (a density perturbation held at one level), and s_loc at the top node falls with the grid."""
    from bvp_chute.solve.problem import Problem
    from bvp_chute.solve.unsteady import Columns, initial_from_solution
    import scipy.linalg as sla
    sc = scenes.builtin("fig9")
    st = census(sc).states[0]
    P = Problem.from_scene(sc, st.holdup)
    tops = []
    for n in (64, 128):
        cols = Columns(P, n)
        s = cols.steady(initial_from_solution(cols, st.solution))
        A, _ = cols.reduced(s.y)
        ev = sla.eigvals(A)
        sl = local_relaxation(cols, s.y)
        tops.append(sl[1])
        # the grid eigenvalue nearest s_loc(m_1) (the top node below the surface) is within 10 % of it
        near = ev[np.argmin(np.abs(ev - sl[1]))]
        assert abs(near - sl[1]) < 0.1 * abs(sl[1])
    assert tops[1] > tops[0] * 0.5 > tops[0]          # -> 0 as the top node approaches m = 0 (m_1 ~ n^-2)


def _beside_fold(sc, f, delta, opt):
    """The stability of the two states nearest the fold ``f`` (in w_top) at holdup f.holdup + delta."""
    c = census(sc, holdup=f.holdup + delta)
    near = sorted(c.states, key=lambda st: abs(math.log(st.w_top / f.w_top)))[:2]
    return [state_stability(sc, st.holdup, st.solution, st.slip_velocity, opt) for st in near]


def _side(f):
    return 1.0 if f.kind == "min" else -1.0        # a min fold has its two states above it


def test_exchange_of_stability_at_a_fold():
    """Beside the lower fold of figures 9-10's scene (census over 0.5-20), the two states that meet there
    differ by one unstable eigenvalue: one real eigenvalue crosses zero at the fold."""
    sc = scenes.builtin("fig10")
    f = census(sc, holdup=(0.5, 20.0)).folds[0]
    sa, sb = _beside_fold(sc, f, _side(f) * 1e-3, StabilityOptions(meshes=(64, 96, 128)))
    assert sa.status == sb.status == "converged"
    assert abs(sa.unstable_eigenvalues - sb.unstable_eigenvalues) % 2 == 1
    assert sa.growth_rate * sb.growth_rate < 0
    for s in (sa, sb):
        assert s.leading.eigenvalue.imag == 0.0 and abs(s.growth_rate) < 1e-4


@pytest.mark.slow
def test_exchange_of_stability_at_every_fold_scales_like_sqrt():
    """At both folds of figures 9-10's scene: odd difference in unstable eigenvalues, opposite growth rates,
    and |growth rate| ~ sqrt(distance to the fold) (ratio sqrt(10) between distances 1e-3 and 1e-4)."""
    sc = scenes.builtin("fig10")
    folds = census(sc, holdup=(0.5, 20.0)).folds
    assert len(folds) == 2
    opt = StabilityOptions(meshes=(64, 96, 128))
    for f in folds:
        rates = []
        for delta in (1e-3, 1e-4):
            sa, sb = _beside_fold(sc, f, _side(f) * delta, opt)
            assert abs(sa.unstable_eigenvalues - sb.unstable_eigenvalues) % 2 == 1
            assert sa.growth_rate * sb.growth_rate < 0
            rates.append(sorted(abs(s.growth_rate) for s in (sa, sb)))
        for k in range(2):
            assert 2.5 < rates[0][k] / rates[1][k] < 3.8          # sqrt(10) = 3.16


def test_options_are_checked_before_any_work():
    with pytest.raises(ValueError, match="meshes"):
        StabilityOptions(meshes=(96,))
    with pytest.raises(ValueError, match="meshes"):
        StabilityOptions(meshes=(128, 96))
    with pytest.raises(ValueError, match="rtol"):
        StabilityOptions(rtol=0.0)


def test_a_state_without_a_profile_fails_with_a_reason():
    sb = state_stability(scenes.builtin("fig10"), 6.216, None)
    assert sb.status == "failed" and "profile" in sb.message and math.isnan(sb.growth_rate) and sb.stable is None


def test_cli_stability_json(tmp_path, capsys):
    from bvp_chute.cli import main
    rc = main(["stability", "fig10", "--out", str(tmp_path / "o"), "--json", "--meshes", "32,48,64"])
    doc = json.loads(capsys.readouterr().out)["result"]
    assert rc == 0
    assert [s["stable"] for s in doc["states"]] == [True, False]
    for s in doc["states"]:
        for key in ("growth_rate", "unstable_eigenvalues", "stable", "holdup", "slip_velocity", "class"):
            assert key in s
    assert (tmp_path / "o" / "stability.png").is_file()
    saved = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert saved["states"][1]["unstable_eigenvalues"] == 1


@pytest.mark.parametrize("argv, needle", [
    (["--meshes", "96"], "--meshes"), (["--meshes", "a,b"], "--meshes"), (["--holdup", "-1"], "--holdup"),
    (["--holdup", "5", "--height", "9"], "both given")])
def test_cli_stability_bad_input(tmp_path, capsys, argv, needle):
    from bvp_chute.cli import main
    rc = main(["stability", "fig10", "--out", str(tmp_path / "o")] + argv)
    assert rc == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
