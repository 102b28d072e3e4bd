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


# ---------------------------------------------------------------------------------------------
# the picture's painter (bvp_chute.io.painter): the same picture, and the command without it
# ---------------------------------------------------------------------------------------------
def test_the_painter_draws_the_picture_the_command_would(tmp_path, capsys, monkeypatch):
    """census.png drawn by the painter process and drawn in the command's own process are the same
    file, byte for byte, for a range and for a holdup (its states marked)."""
    from bvp_chute.io import painter
    if not painter.ENABLED:
        pytest.skip("no painter on this system")
    started = []
    real_start = painter.start
    monkeypatch.setattr(painter, "start", lambda *a, **k: started.append(real_start(*a, **k)) or started[-1])
    for args in (["--holdup", "0.5:8"], ["--holdup", "6.15"]):
        monkeypatch.setattr(painter, "ENABLED", True)
        assert main(["census", "fig9", *args, "--out", str(tmp_path / "a"), "--quiet"]) in (0, 1)
        monkeypatch.setattr(painter, "ENABLED", False)
        assert main(["census", "fig9", *args, "--out", str(tmp_path / "b"), "--quiet"]) in (0, 1)
        assert (tmp_path / "a" / "census.png").read_bytes() == (tmp_path / "b" / "census.png").read_bytes(), args
    assert len(started) == 4 and started[0] is not None and started[1] is None
    assert all(p._proc.poll() is not None for p in started if p is not None)      # no painter outlives its command


def test_a_painter_that_cannot_draw_leaves_the_picture_to_the_command(tmp_path, monkeypatch):
    """A painter that fails (here: asked for a function its module does not have) answers no, and the
    command draws the picture itself: the same file as without a painter."""
    from bvp_chute.io import painter
    if not painter.ENABLED:
        pytest.skip("no painter on this system")
    real_start = painter.start
    monkeypatch.setattr(painter, "start", lambda module, function, warm=None: real_start(module, "no_such_function"))
    assert main(["census", "fig9", "--holdup", "0.5:8", "--out", str(tmp_path / "a"), "--quiet"]) == 0
    monkeypatch.setattr(painter, "ENABLED", False)
    assert main(["census", "fig9", "--holdup", "0.5:8", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert (tmp_path / "a" / "census.png").read_bytes() == (tmp_path / "b" / "census.png").read_bytes()


def test_with_a_painter_the_command_itself_imports_no_matplotlib(tmp_path):
    """The point of the painter: matplotlib is imported by it, not by the command (whose census runs
    meanwhile); the painter imports numpy, matplotlib and the drawing modules only, not the package."""
    import os
    import subprocess
    import sys
    from bvp_chute.io import painter
    if not painter.ENABLED:
        pytest.skip("no painter on this system")
    code = ("import sys, io, contextlib\nfrom bvp_chute import cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    rc = cli.main(['census', 'fig9', '--holdup', '0.5:2', '--out', sys.argv[1]])\n"
            "print('matplotlib' in sys.modules)\nsys.exit(rc)\n")
    run = subprocess.run([sys.executable, "-c", code, str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=300, env={**os.environ, "BVP_CHUTE_PAINTER": "1"})
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "False"
    assert (tmp_path / "out" / "census.png").stat().st_size > 10000
    probe = ("import runpy, sys\nsys.argv = [sys.argv[1], 'bvp_chute.io.census_draw', 'draw', '']\n"
             "try:\n    runpy.run_path(sys.argv[0], run_name='__main__')\nfinally:\n"
             "    print(sorted(m for m in sys.modules if m.startswith('bvp_chute')))\n")
    seen = subprocess.run([sys.executable, "-c", probe, painter.__file__], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=120)
    assert seen.returncode == 0, seen.stderr
    assert seen.stdout.strip() == "['bvp_chute', 'bvp_chute.io', 'bvp_chute.io.census_draw', 'bvp_chute.io.style']"
