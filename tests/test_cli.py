"""The ``chute`` command, run as a subprocess: outputs, exit codes and one-line errors.

Exit codes: 0 success, 1 no flowing solution (summary still written), 2 invalid input or
usage (one line on stderr, naming the key, no traceback).  Only fast scenes are solved
here (figure 9 in well under a second; the failing scene with a single start).
"""
from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path


import pytest

from bvp_chute import ModelOptions
from conftest import readme_scene
from bvp_chute.model.scenes import BUILTIN, FIGURES

ROOT = Path(__file__).resolve().parents[1]

PROFILE_COLUMNS = ["eta", "u", "nu", "w", "N", "S", "K", "production", "dissipation"]
SUMMARY_KEYS = {"status", "success", "message", "holdup", "alpha_deg", "slip_velocity",
                "surface_velocity", "flow_rate", "wall_nu", "wall_w", "max_nu", "height", "mean_nu",
                "max_rms_residual", "mass_balance_error", "momentum_balance_error",
                "energy_balance_error", "nodes", "wall_time_s"}
SURFACE_KEYS = {"0.01", "0.001", "0.0001"}

SCENE = readme_scene().replace('name = "fig9"', 'name = "fig9_file"', 1)

#: Frictionless spheres on a 60 degree chute: production exceeds dissipation everywhere
#: (the energy budget in the message says so), so there is no steady flowing state.
NO_FLOW = SCENE.replace("alpha_deg = 20.7", "alpha_deg = 60.0").replace('"fig9_file"', '"steep"')


def chute(*args, cwd):
    return subprocess.run([sys.executable, "-m", "bvp_chute", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_solve_scene_file_writes_profile_summary_and_picture(tmp_path):
    (tmp_path / "scene.toml").write_text(SCENE)
    p = chute("solve", "scene.toml", "--out", "out", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = tmp_path / "out"
    rows = _rows(out / "profile.csv")
    assert rows[0] == PROFILE_COLUMNS
    data = [[float(v) for v in r] for r in rows[1:]]
    assert len(data) > 50 and all(math.isfinite(v) for r in data for v in r)
    eta = [r[0] for r in data]
    assert eta == sorted(eta) and abs(eta[0]) < 1e-9          # wall first
    d = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(d)
    assert set(d["height"]) == SURFACE_KEYS and set(d["mean_nu"]) == SURFACE_KEYS
    assert d["status"] == "converged" and d["success"] is True and d["holdup"] == 2.461
    assert d["alpha_deg"] == 20.7 and d["nodes"] == len(data)
    assert d["mass_balance_error"] < 1e-6 and d["momentum_balance_error"] < 1e-6
    # the summary records the model variant that ran and the input it came from
    assert d["variant"] == "ma_ahmadi" and d["model"] == ModelOptions().record()
    assert d["model"]["reading"] == "derived" and d["reading"] == "derived"
    assert d["admissibility"] == "flowing" and d["admissibility_reasons"] == [] and d["candidate"] is None
    assert d["scene"] == "fig9_file" and d["source"] == "scene.toml" and d["method"] == "collocation"
    assert (out / "profile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote out/profile.png" in p.stdout.replace("\\", "/")


def test_no_flow_exits_1_and_still_writes_the_summary(tmp_path):
    (tmp_path / "steep.toml").write_text(NO_FLOW)
    out = tmp_path / "out"
    out.mkdir()
    # a picture chute did not write (no run.json lists it) is the user's: left alone, never listed
    # (tests/test_cli_runs.py: a picture of chute's own earlier run is removed)
    (out / "profile.png").write_bytes(b"a picture of the user's")
    p = chute("solve", "steep.toml", "--out", "out", "--guess", "dense", cwd=tmp_path)
    assert p.returncode == 1, p.stderr
    d = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(d)
    assert d["success"] is False and d["status"] != "converged" and d["message"]
    assert d["slip_velocity"] is None
    assert _rows(out / "profile.csv") == [PROFILE_COLUMNS]
    assert (out / "profile.png").read_bytes() == b"a picture of the user's"
    assert "profile.png" not in json.loads((out / "run.json").read_text())["files"]
    assert d["status"] in p.stdout and "Traceback" not in p.stderr


def test_check_and_the_console_script(tmp_path):
    (tmp_path / "scene.toml").write_text(SCENE)
    exe = shutil.which("chute")
    cmd = [exe] if exe else [sys.executable, "-m", "bvp_chute"]
    p = subprocess.run(cmd + ["check", "scene.toml"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert "valid scene 'fig9_file'" in p.stdout and "ma_ahmadi" in p.stdout
    assert not (tmp_path / "out").exists()                      # check solves nothing


def _edit(old, new):
    assert old in SCENE
    return SCENE.replace(old, new, 1)


#: kind -> (scene-file text or None, arguments, substrings of the one-line message)
BAD = {
    "unknown key": (_edit("alpha_deg = 20.7", "alpha_deg = 20.7\nalpha_dge = 20.7"), ["check", "bad.toml"],
                    ["flow.alpha_dge", "20.7", "not a known key", "allowed"]),
    "wrong type": (_edit("r = 0.8", 'r = "0.8"'), ["check", "bad.toml"],
                   ["particles.r", '"0.8"', "a number"]),
    "missing required key": (_edit("d_hat = 0.5\n", ""), ["check", "bad.toml"],
                             ["wall.d_hat", "missing", "allowed"]),
    "out of range": (_edit("alpha_deg = 20.7", "alpha_deg = 95.0"), ["solve", "bad.toml", "--out", "o"],
                     ["flow.alpha_deg", "95", "0 < alpha_deg < 90"]),
    "holdup and height": (_edit("holdup = 2.461", "holdup = 2.461\nheight = 23.0"), ["check", "bad.toml"],
                          ["flow.holdup", "flow.height", "exactly one"]),
    "unknown built-in": (None, ["solve", "fig99", "--out", "o"], ["scene = 'fig99'", "built-in", "allowed"]),
    "bad usage": (None, ["sweep", "fig9", "--param", "alpha_deg", "--values", "20:21"],
                  ["--values", "20:21", "A:B:N"]),
}
#: More bad input, run in-process through ``cli.main`` (the same code path, without paying
#: an interpreter start-up each).
BAD_IN_PROCESS = {
    "missing file": (None, ["check", "nothere.toml"], ["nothere.toml", "no such file"]),
    "no command": (None, [], ["COMMAND"]),
    "unknown command": (None, ["frobnicate"], ["frobnicate"]),
    "bad option value": (None, ["solve", "fig9", "--tol", "small"], ["--tol", "small"]),
    "option out of range": (None, ["solve", "fig9", "--tol", "5", "--out", "o"], ["--tol", "5", "allowed"]),
    "sweep without --param": (None, ["sweep", "fig9", "--values", "20:21:3"], ["--param"]),
    "sweep bad --param": (None, ["sweep", "fig9", "--param", "colour", "--values", "20:21:3"],
                          ["--param", "colour", "alpha_deg"]),
    "method unknown": (_edit('"collocation"', '"simplex"'), ["check", "bad.toml"],
                       ["solver.method", '"simplex"', "'collocation', 'paper'"]),
    "sweep value out of range": (None, ["sweep", "fig9", "--param", "alpha_deg", "--values", "80:100:3"],
                                 ["--values", "alpha_deg = 90.0", "0 < alpha_deg < 90"]),
}


@pytest.fixture(scope="module")
def bad_runs(tmp_path_factory):
    """Every BAD case run once, several at a time (each run is mostly interpreter start-up)."""
    def run(kind):
        text, args, _ = BAD[kind]
        d = tmp_path_factory.mktemp(kind.replace(" ", "_").replace("-", ""))
        if text is not None:
            (d / "bad.toml").write_text(text)
        return d, chute(*args, cwd=d)

    with ThreadPoolExecutor(max_workers=4) as pool:
        return dict(zip(BAD, pool.map(run, BAD)))


@pytest.mark.parametrize("kind", list(BAD))
def test_bad_input_exits_2_with_one_line(kind, bad_runs):
    d, p = bad_runs[kind]
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert p.stdout == "" and "Traceback" not in p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("chute: error: "), p.stderr
    for s in BAD[kind][2]:
        assert s in lines[0], (s, lines[0])
    assert not (d / "o").exists()             # nothing is written for bad input


@pytest.mark.parametrize("kind", list(BAD_IN_PROCESS))
def test_more_bad_input_exits_2_with_one_line(kind, tmp_path, monkeypatch, capsys):
    from bvp_chute.cli import main
    text, args, parts = BAD_IN_PROCESS[kind]
    monkeypatch.chdir(tmp_path)
    if text is not None:
        (tmp_path / "bad.toml").write_text(text)
    assert main(args) == 2
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert out == "" and len(lines) == 1 and lines[0].startswith("chute: error: "), err
    for s in parts:
        assert s in lines[0], (s, lines[0])
    assert not (tmp_path / "o").exists()


def test_sweep_over_three_values(tmp_path):
    p = chute("sweep", "fig9", "--param", "alpha_deg", "--values", "20.7:21.7:3", "--out", "sw",
              cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    rows = _rows(tmp_path / "sw" / "sweep.csv")
    head, body = rows[0], rows[1:]
    assert head[:2] == ["param", "value"] and SUMMARY_KEYS - {"height", "mean_nu"} <= set(head)
    assert {"height_0.001", "mean_nu_0.001", "reached"} <= set(head)
    assert len(body) == 3
    col = {k: [r[i] for r in body] for i, k in enumerate(head)}
    assert [float(v) for v in col["value"]] == pytest.approx([20.7, 21.2, 21.7], abs=1e-12)
    assert [float(v) for v in col["alpha_deg"]] == pytest.approx([20.7, 21.2, 21.7], abs=1e-12)
    assert col["status"] == ["converged"] * 3 and col["param"] == ["alpha_deg"] * 3
    assert "continued from" in col["reached"][1]                   # warm start
    # the three rows are three different solutions (the warm start moved with alpha)
    assert len(set(col["slip_velocity"])) == 3
    assert (tmp_path / "sw" / "profiles.png").read_bytes()[:4] == b"\x89PNG"
    for v in ("20.7", "21.2", "21.7"):
        sub = tmp_path / "sw" / f"alpha_deg_{v}"
        assert _rows(sub / "profile.csv")[0] == PROFILE_COLUMNS
        assert json.loads((sub / "summary.json").read_text())["scene"] == f"fig9_alpha_deg{v}"
    assert "3/3" in p.stderr                                       # the progress counter


def test_scenes_lists_every_figure_and_prints_a_loadable_file(tmp_path):
    p = chute("scenes", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    listed = {ln.split()[0] for ln in p.stdout.splitlines() if ln.startswith("fig")}
    assert listed == set(BUILTIN) and set(FIGURES) == set(range(3, 20))
    p = chute("scenes", "fig14_mu0.2", cwd=tmp_path)
    assert p.returncode == 0 and "mu = 0.2" in p.stdout and "not stated in the paper" in p.stdout
    (tmp_path / "mine.toml").write_text(p.stdout)
    p = chute("check", "mine.toml", cwd=tmp_path)
    assert p.returncode == 0 and "'fig14_mu0.2'" in p.stdout, p.stderr


@pytest.mark.slow          # 8 s: the command end to end; the §5 scheme itself is tested fast in test_paper_scheme.py
def test_crosscheck_command_and_method_paper(tmp_path):
    """`chute crosscheck` and a scene with method = "paper" run both solvers and compare."""
    scene10 = SCENE.replace("holdup = 2.461", "holdup = 6.216")
    (tmp_path / "s10.toml").write_text(scene10)
    p = chute("crosscheck", "s10.toml", "--out", "xc", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    d = json.loads((tmp_path / "xc" / "crosscheck.json").read_text())
    assert d["paper"]["status"] == "converged" and d["agree"]
    # the §5 scheme at n = 150 agrees with collocation to its grid's accuracy (~1e-4, see
    # validation/results/paper_scheme_grid_refinement.md)
    for k, v in d["comparison"]["scalars"].items():
        assert abs(v["rel"]) < 1e-3, k
    assert (tmp_path / "xc" / "crosscheck.png").read_bytes()[:4] == b"\x89PNG"
    (tmp_path / "p10.toml").write_text(scene10.replace('method = "collocation"', 'method = "paper"'))
    p = chute("solve", "p10.toml", "--out", "ps", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    assert json.loads((tmp_path / "ps" / "crosscheck.json").read_text())["agree"]


def test_check_lists_every_problem_of_a_file_one_line_each(tmp_path, monkeypatch, capsys):
    from bvp_chute.cli import main
    text = _edit("alpha_deg = 20.7", "alpha_deg = 95.0\nalpha_dge = 20.7")
    text = text.replace("holdup = 2.461 ", "holdup = 2.461\nheight = 23.0 ", 1)
    (tmp_path / "bad.toml").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert main(["check", "bad.toml"]) == 2
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert cap.out == "" and len(lines) == 3 and all(x.startswith("chute: error: bad.toml: ") for x in lines)
    assert {x.split(": ")[3].split(" ")[0] for x in lines} == {"flow.alpha_deg", "flow.alpha_dge", "flow.holdup"}


def test_a_long_failure_message_is_wrapped_on_the_terminal_and_whole_in_the_summary(tmp_path, monkeypatch,
                                                                                     capsys):
    from bvp_chute.cli import WIDTH, main
    (tmp_path / "steep.toml").write_text(NO_FLOW)
    monkeypatch.chdir(tmp_path)
    assert main(["solve", "steep.toml", "--out", "o", "--guess", "dense"]) == 1
    lines = capsys.readouterr().out.splitlines()
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    message = summary["message"]
    assert len(message) > 2 * WIDTH                              # long enough to need wrapping
    assert all(len(ln) <= WIDTH for ln in lines)
    n = 1 + next(i for i, ln in enumerate(lines[1:]) if not ln.startswith("    "))
    assert n >= 3                                                # the status line and its continuations
    assert " ".join(" ".join(lines[:n]).split()) == f"steep: {summary['status']} ({' '.join(message.split())})"

def test_branch_without_a_start_says_which_start_has_a_state(tmp_path, monkeypatch, capsys):
    from bvp_chute.cli import main
    monkeypatch.chdir(tmp_path)
    # figure 9 under derived has no dense state; the README's branch picture is of --reading printed
    assert main(["branch", "fig9", "--param", "alpha_deg", "--range", "19:23", "--guess", "dense", "--out",
                 "br"]) == 1
    out = " ".join(capsys.readouterr().out.split())
    assert "fig9: no start (not_converged" in out
    assert "without --guess dense, the census finds 1 state(s), and the branch starts from the densest flowing " \
           "one, a dilute flowing state, under the derived reading" in out
    assert "`chute census fig9` lists every steady state" in out and "--reading printed" in out
