"""The command line as an interface: versions, help, run.json, folders that never mix runs, --json, --quiet,
Ctrl-C."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bvp_chute.cli import _parser, main
from bvp_chute.io.runlog import package_version

ROOT = Path(__file__).resolve().parents[1]


def _interactive_sigint():
    """In the child, before it runs: SIGINT to its default, as a terminal gives it. A suite started in the
    background by a non-interactive shell (``nohup pytest &``) ignores SIGINT, the children inherit that,
    and Python then installs no KeyboardInterrupt handler: a Ctrl-C test would test the shell, not chute."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _chute(*args, cwd, **kw):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "bvp_chute", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env=env, **kw)


def test_version_names_the_package_version(tmp_path):
    p = _chute("--version", cwd=tmp_path)
    assert p.returncode == 0
    assert p.stdout.startswith(f"chute (bvp_chute) {package_version()}")


def test_every_argument_of_every_command_has_help():
    ap = _parser()
    sub = next(a for a in ap._actions if a.__class__.__name__ == "_SubParsersAction")
    missing = [f"{name} {a.dest}" for name, p in sub.choices.items() for a in p._actions
               if a.help is None or not str(a.help).strip()]
    assert not missing, missing
    assert all(a.help for a in ap._actions if a.dest != "cmd")
    for name, p in sub.choices.items():
        assert any(a.dest == "json" for a in p._actions) and any(a.dest == "quiet" for a in p._actions), name


def test_run_json_records_the_run_and_a_later_run_removes_its_own_files(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["solve", "fig9", "--out", str(out)]) == 0
    rec = json.loads((out / "run.json").read_text())
    assert rec["state"] == "complete" and rec["exit_code"] == 0
    assert rec["version"] == package_version() and "commit" in rec
    assert set(rec["files"]) == {"profile.csv", "summary.json", "profile.png"}
    s = json.loads((out / "summary.json").read_text())
    assert s["version"] == package_version() and "commit" in s
    (out / "mine.txt").write_text("not the command's")
    # a failing run into the same folder: the old picture must not survive beside the new summary
    assert main(["solve", "fig9", "--out", str(out), "--guess", "dense", "--no-continuation"]) == 1
    rec2 = json.loads((out / "run.json").read_text())
    assert rec2["exit_code"] == 1 and "profile.png" not in rec2["files"]
    assert not (out / "profile.png").exists()
    assert (out / "mine.txt").read_text() == "not the command's"


@pytest.mark.parametrize("argv", [["solve", "fig9", "--out", ""], ["solve", "fig7", "--all", "--out", "NEW"],
                                  ["sweep", "fig9", "--param", "nope", "--values", "1:2:3", "--out", "NEW"],
                                  ["solve", "no_such_scene", "--out", "NEW"]])
def test_an_input_error_exits_2_and_creates_nothing(tmp_path, argv, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("chute: error:") and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_json_prints_one_document_on_stdout(tmp_path, capsys):
    assert main(["solve", "fig9", "--out", str(tmp_path / "j"), "--json"]) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    assert doc["exit_code"] == 0 and doc["run"]["state"] == "complete"
    assert doc["result"]["success"] is True and abs(doc["result"]["slip_velocity"] - 2.38887) < 1e-4
    assert "slip velocity" in cap.err                     # the usual messages moved to stderr


def test_quiet_prints_nothing_but_writes_everything(tmp_path, capsys):
    assert main(["sweep", "fig9", "--param", "alpha_deg", "--values", "20.7,21", "--out", str(tmp_path / "q"),
                 "--quiet"]) == 0
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err == ""
    assert (tmp_path / "q" / "sweep.csv").exists()


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_ctrl_c_ends_with_one_line_exit_130_and_marks_the_run(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.Popen([sys.executable, "-m", "bvp_chute", "extremes", "--out", "x", "--quiet"], cwd=tmp_path,
                         env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_interactive_sigint)
    t0 = time.time()
    while not (tmp_path / "x" / "run.json").exists() and time.time() - t0 < 60:
        time.sleep(0.1)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    run = tmp_path / "x" / "run.json"
    assert p.returncode == 130, (err, out, run.read_text() if run.exists() else None,
                                 [ln for ln in (tmp_path / "x" / "extremes.csv").read_text().splitlines()
                                  if ",error," in ln] if (tmp_path / "x" / "extremes.csv").exists() else None)
    assert err.strip().splitlines() == [f"chute: interrupted; {Path('x') / 'run.json'} marks the run interrupted"]
    assert json.loads((tmp_path / "x" / "run.json").read_text())["state"] == "interrupted"


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_ctrl_c_with_json_still_prints_one_json_document(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.Popen([sys.executable, "-m", "bvp_chute", "extremes", "--out", "x", "--json", "--quiet"],
                         cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_interactive_sigint)
    # run.json appears (renamed into place whole) once the command is inside its run: a SIGINT from
    # then on is the user's Ctrl-C during the work
    t0 = time.time()
    while not (tmp_path / "x" / "run.json").exists() and time.time() - t0 < 60 and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    doc = json.loads(out)                                   # exactly one document, nothing else
    assert doc["exit_code"] == 130 and doc["interrupted"] is True
    assert doc["run"]["state"] == "interrupted" and doc["run"]["exit_code"] == 130
    assert err.strip().splitlines() == [f"chute: interrupted; {Path('x') / 'run.json'} marks the run interrupted"]


def test_a_ctrl_c_that_python_drops_inside_a_callback_still_ends_the_run_interrupted(capsys, monkeypatch):
    # The interrupt CI once lost: SIGINT arrived while the import system ran a weakref callback of its
    # module locks; Python printed "Exception ignored in ... KeyboardInterrupt" and the command went on to
    # exit 0. Here the same drop happens on purpose, in a command that would otherwise finish normally.
    import weakref
    from bvp_chute import cli
    after = []

    def command(args, run):
        class Held:
            pass
        held = Held()

        def callback(_):
            raise KeyboardInterrupt           # raised where Python cannot propagate it
        ref = weakref.ref(held, callback)
        del held                               # the callback runs now; its exception is "ignored"
        def more_work():
            after.append(ref)
        more_work()                            # the interrupt, raised again on entry, stops the work here
        return 0

    monkeypatch.setitem(cli._COMMANDS, "scenes", command)
    assert main(["scenes", "--json"]) == 130
    captured = capsys.readouterr()
    assert json.loads(captured.out)["interrupted"] is True
    assert captured.err.strip().splitlines() == ["chute: interrupted"]      # no "Exception ignored" lines
    assert after == []


def test_a_run_leaves_the_interpreter_hooks_as_it_found_them(capsys):
    hook, trace = sys.unraisablehook, sys.gettrace()
    assert main(["scenes"]) == 0
    assert sys.unraisablehook is hook and sys.gettrace() is trace


def test_a_normal_json_document_says_it_was_not_interrupted(tmp_path, capsys):
    assert main(["scenes", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["interrupted"] is False


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX pipes")
def test_a_closed_pipe_on_stdout_ends_quietly(tmp_path):
    """``chute scenes | head -2``: the reader has gone before chute writes (the read end is closed
    before it starts), so every write fails with EPIPE, deterministically."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r, w = os.pipe()
    os.close(r)
    try:
        p = subprocess.run([sys.executable, "-m", "bvp_chute", "scenes"], cwd=tmp_path, env=env, stdout=w,
                           stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(w)
    assert p.returncode == 141 and p.stderr == ""


def test_all_for_a_height_scene_says_what_to_do(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["solve", "fig11_alpha17", "--all"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and list(tmp_path.iterdir()) == []
    assert "--all needs a holdup; scene 'fig11_alpha17' gives flow.height = 20" in err
    assert "`chute scenes fig11_alpha17 > fig11_alpha17.toml`" in err and "flow.holdup = M" in err
    # the hint works: the scene written out, its height replaced by a holdup, passes the check
    assert main(["scenes", "fig11_alpha17"]) == 0
    text = capsys.readouterr().out
    lines = [ln for ln in text.splitlines() if not ln.startswith(("height =", "surface_nu ="))]
    lines.insert(lines.index("[flow]") + 1, "holdup = 10.0")
    (tmp_path / "fig11_alpha17.toml").write_text("\n".join(lines) + "\n")
    assert main(["check", "fig11_alpha17.toml"]) == 0


def _module_state():
    """The module-level objects of the command line's modules and the attributes of their classes, by
    identity (lists, dicts and sets also by value): what one main() call could leave behind for the next."""
    from bvp_chute import cli
    from bvp_chute.io import progress, runlog
    out = {}
    for m in (cli, progress, runlog):
        for k, v in vars(m).items():
            out[(m.__name__, k)] = (id(v), list(v) if isinstance(v, (list, dict, set)) else None)
            if isinstance(v, type) and v.__module__ == m.__name__:
                for a, x in vars(v).items():
                    out[(m.__name__, k, a)] = (id(x), list(x) if isinstance(x, (list, dict, set)) else None)
    return out


def test_a_main_call_inside_another_leaves_the_outer_run_alone(tmp_path, capsys, monkeypatch):
    import bvp_chute.cli as cli
    outer, inner = tmp_path / "outer", tmp_path / "inner"
    outer.mkdir()
    (outer / "profile.csv").write_text("the user's\n")      # moved aside by the outer run: a note, unless --quiet
    real, codes = cli.solve, []

    def solve_with_a_nested_run(*a, **kw):
        if not codes:                 # once: a second, different command line (not --quiet) inside the first
            codes.append(None)
            codes[0] = main(["solve", "fig9", "--out", str(inner), "--guess", "dense", "--no-continuation"])
        return real(*a, **kw)

    monkeypatch.setattr(cli, "solve", solve_with_a_nested_run)
    assert main(["solve", "fig9", "--out", str(outer), "--json", "--quiet"]) == 0
    assert codes == [1]                                      # the inner run: its own exit code
    cap = capsys.readouterr()
    assert cap.err == ""                                     # the outer run is still --quiet after the inner one
    doc = json.loads(cap.out)                                # one document: the outer run's
    assert doc["result"]["success"] is True and doc["result"]["slip_velocity"] == pytest.approx(2.38887, abs=1e-4)
    for folder, files, code in ((outer, {"profile.csv", "summary.json", "profile.png"}, 0),
                                (inner, {"profile.csv", "summary.json"}, 1)):
        rec = json.loads((folder / "run.json").read_text())
        assert rec["state"] == "complete" and rec["exit_code"] == code, folder
        assert set(rec["files"]) == files, folder
    assert doc["run"] == json.loads((outer / "run.json").read_text())
    assert (outer / "profile.csv.bak").read_text() == "the user's\n"


def test_a_failed_main_call_leaves_nothing_for_the_next(tmp_path, capsys, monkeypatch):
    import bvp_chute.cli as cli
    from bvp_chute.io import runlog

    def defect(*a, **kw):
        raise RuntimeError("a defect inside the command")

    monkeypatch.setattr(cli, "solve", defect)
    before = _module_state()
    with pytest.raises(RuntimeError, match="a defect"):
        main(["solve", "fig9", "--out", str(tmp_path / "a"), "--quiet"])
    assert json.loads((tmp_path / "a" / "run.json").read_text())["state"] == "failed"
    assert _module_state() == before and runlog.active() is None
    monkeypatch.undo()
    capsys.readouterr()
    # the next call: another command, not --quiet, no folder of its own
    assert main(["check", "fig9", "--json"]) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    assert doc["run"] is None and doc["result"]["valid"] is True and doc["result"]["scene"] == "fig9"
    assert "valid scene 'fig9'" in cap.err
