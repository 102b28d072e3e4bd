"""``chute census``: its outputs, its exit codes, its JSON; ``chute solve`` says how many states there are."""
import csv
import json

import pytest

from bvp_chute.cli import main
from bvp_chute.solve.census import CLASSES


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_census_at_the_scene_holdup_writes_its_three_files(tmp_path, capsys):
    out = tmp_path / "c"
    rc = main(["census", "fig9", "--out", str(out), "--json"])
    doc = _json(capsys)
    assert rc == 0 and doc["exit_code"] == 0
    res = doc["result"]
    assert res["n_states"] == 1 and res["n_flowing"] == 1
    st = res["states"][0]
    for k in ("holdup", "w_top", "slip_velocity", "surface_velocity", "height", "max_nu", "class"):
        assert k in st, k
    assert st["class"] == "flowing" and st["slip_velocity"] == pytest.approx(2.3888651107495, rel=1e-8)
    assert st["height"] == pytest.approx(37.533165162947626, rel=1e-8)
    assert isinstance(res["folds"], list) and len(res["folds"]) == 2          # of the range drawn, 0.1-20
    assert res["reading"] == "derived" and "certificate" in res and res["w_range"][0] <= 0.01
    for f in ("states.csv", "census.png", "summary.json", "run.json"):
        assert (out / f).is_file(), f
    rows = list(csv.DictReader((out / "states.csv").open()))
    assert rows and {r["reading"] for r in rows} == {"derived"}
    assert {r["class"] for r in rows} <= set(CLASSES)
    assert all(0 <= float(r["near_packed_share"]) <= 1 for r in rows)
    assert json.loads((out / "summary.json").read_text())["n_states"] == 1


def test_no_state_is_exit_1_with_the_certificate(tmp_path, capsys):
    rc = main(["census", "fig5", "--out", str(tmp_path / "c5")])
    text = capsys.readouterr().out
    assert rc == 1
    assert "0 steady state(s) at holdup 3.282" in text and "no zero for w_top" in text


@pytest.mark.parametrize("args, what", [(["--holdup", "3:1"], "--holdup"), (["--holdup", "x"], "--holdup"),
                                        (["--holdup", "2", "--height", "10"], "both"),
                                        (["--height", "-3"], "--height")])
def test_bad_input_is_exit_2_and_writes_nothing(tmp_path, capsys, args, what):
    out = tmp_path / "bad"
    rc = main(["census", "fig9", "--out", str(out), *args])
    assert rc == 2 and what in capsys.readouterr().err
    assert not out.exists()


def test_solve_says_how_many_other_states_there_are(tmp_path, capsys):
    rc = main(["solve", "fig9", "--reading", "printed_wall", "--out", str(tmp_path / "s"), "--json"])
    res = _json(capsys)["result"]
    assert rc == 0
    cen = res["census"]
    assert cen["states"] == 2 and cen["by_class"] == {"flowing": 2} and cen["this"] == 2
    assert "chute census fig9 --holdup 2.461" in cen["how"]
    assert "1 other steady state" in res["message"]
