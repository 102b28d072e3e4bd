"""A command owns exactly the files it wrote (bvp_chute.io.runlog): run.json lists what the run
wrote as it wrote it, with each file's size and SHA-256, and the next run into the folder removes
only those of them that are unchanged.  Nothing else in the folder is ever removed or overwritten.

Only figure 9's scene is solved here (well under a second a solve).  The profile pictures are
drawn as an empty figure (``cheap_pictures``): what is tested is which files are written and
recorded, and every picture still goes through the same writer (``runlog.save_figure``); the
pictures themselves are tested in tests/test_plots.py.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from bvp_chute.cli import main
from bvp_chute.io import runlog
from bvp_chute.io.runlog import RunFolder, checksum


@pytest.fixture(autouse=True)
def cheap_pictures(monkeypatch):
    from matplotlib.figure import Figure
    import bvp_chute.io.plots as plots
    monkeypatch.setattr(plots, "profiles_figure", lambda *a, **kw: Figure(figsize=(1, 1)))


def _record(folder) -> dict:
    return json.loads((Path(folder) / "run.json").read_text())


def _on_disk(folder) -> set:
    """Every file under ``folder`` except run.json and hidden folders: what the run left."""
    out = set()
    for root, dirs, files in os.walk(folder):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        for f in files:
            rel = (Path(root) / f).relative_to(folder).as_posix()
            if rel != "run.json":
                out.add(rel)
    return out


def _assert_record_matches_disk(folder):
    rec = _record(folder)
    assert set(rec["files"]) == _on_disk(folder)
    assert set(rec["checksums"]) == set(rec["files"])
    for rel, c in rec["checksums"].items():
        assert c == checksum(Path(folder) / rel), rel


def test_the_reproducer_keeps_notes_and_a_subfolder_of_the_user(tmp_path, capsys):
    p = tmp_path / "p"
    (p / "sub").mkdir(parents=True)
    (p / "notes.md").write_text("x\n")
    (p / "sub" / "x.txt").write_text("mine\n")
    assert main(["solve", "fig9", "--out", str(p)]) == 0
    assert set(_record(p)["files"]) == {"profile.csv", "summary.json", "profile.png"}
    assert main(["solve", "fig9", "--out", str(p)]) == 0
    assert (p / "notes.md").read_text() == "x\n" and (p / "sub" / "x.txt").read_text() == "mine\n"
    assert set(_record(p)["files"]) == {"profile.csv", "summary.json", "profile.png"}
    assert "chute: note" not in capsys.readouterr().err       # nothing of chute's was changed: nothing to say


def test_out_dot_leaves_the_working_folder_alone(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "data.csv").write_text("1,2\n")
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "b.txt").write_text("b\n")
    (tmp_path / "empty").mkdir()
    for _ in range(2):
        assert main(["solve", "fig9", "--out", ".", "--quiet"]) == 0
    assert (tmp_path / "data.csv").read_text() == "1,2\n" and (tmp_path / "d" / "b.txt").read_text() == "b\n"
    assert (tmp_path / "empty").is_dir()
    assert set(_record(tmp_path)["files"]) == {"profile.csv", "summary.json", "profile.png"}


def test_a_file_edited_while_a_branch_runs_is_not_taken_for_its_output(tmp_path, monkeypatch):
    import bvp_chute.studies.branch as branch
    out = tmp_path / "br"
    out.mkdir()
    (out / "log.txt").write_text("before\n")
    real = branch.follow_both

    def follow_and_edit(*args, **kw):
        # the user edits one file and makes another while the command runs
        (out / "log.txt").write_text("edited during the run\n")
        (out / "new.txt").write_text("made during the run\n")
        return real(*args, **kw)

    monkeypatch.setattr(branch, "follow_both", follow_and_edit)
    argv = ["branch", "fig9", "--param", "alpha_deg", "--range", "20.6:20.8", "--max-points", "3", "--out",
            str(out), "--quiet"]
    assert main(argv) == 0
    assert set(_record(out)["files"]) == {"branch.csv", "branch.json", "branch.png"}
    monkeypatch.setattr(branch, "follow_both", real)
    assert main(argv) == 0
    assert (out / "log.txt").read_text() == "edited during the run\n"
    assert (out / "new.txt").read_text() == "made during the run\n"


def test_an_output_the_user_changed_is_kept_and_named(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["solve", "fig9", "--out", str(out)]) == 0
    (out / "profile.png").write_bytes(b"my annotated picture")
    (out / "summary.json").write_text((out / "summary.json").read_text() + "\n")   # one byte more
    capsys.readouterr()
    # a failing run: it writes no picture, so the changed one stays where it is; it writes a summary,
    # so the changed summary is moved aside first
    assert main(["solve", "fig9", "--out", str(out), "--guess", "dense", "--no-continuation"]) == 1
    err = capsys.readouterr().err
    assert (out / "profile.png").read_bytes() == b"my annotated picture"
    assert (out / "summary.json.bak").read_text().endswith("}\n\n")
    assert json.loads((out / "summary.json").read_text())["success"] is False
    assert f"chute: note: {out / 'profile.png'}: changed since chute wrote it; left in place" in err
    assert "moved aside to summary.json.bak" in err
    rec = _record(out)
    assert {k["path"] for k in rec["kept"]} == {"profile.png", "summary.json"}
    assert set(rec["files"]) == {"profile.csv", "summary.json"}           # neither the picture nor the .bak


def test_a_users_file_at_an_output_path_is_moved_aside_not_overwritten(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "profile.csv").write_text("the user's own table\n")
    assert main(["solve", "fig9", "--out", str(out)]) == 0
    assert (out / "profile.csv.bak").read_text() == "the user's own table\n"
    assert "moved aside to profile.csv.bak" in capsys.readouterr().err
    assert set(_record(out)["files"]) == {"profile.csv", "summary.json", "profile.png"}


def test_own_unchanged_files_are_replaced_and_emptied_folders_removed(tmp_path):
    out = tmp_path / "s"
    assert main(["sweep", "fig9", "--param", "alpha_deg", "--values", "20.7,20.8", "--out", str(out),
                 "--quiet"]) == 0
    (out / "alpha_deg_20.8" / "mine.txt").write_text("keep me and my folder\n")
    assert main(["sweep", "fig9", "--param", "alpha_deg", "--values", "20.9", "--out", str(out), "--quiet"]) == 0
    assert not (out / "alpha_deg_20.7").exists()                       # emptied by the removal: removed
    assert (out / "alpha_deg_20.8").is_dir() and not (out / "alpha_deg_20.8" / "profile.csv").exists()
    assert (out / "alpha_deg_20.8" / "mine.txt").exists()
    assert set(_record(out)["files"]) == {"sweep.csv", "profiles.png", "alpha_deg_20.9/profile.csv",
                                          "alpha_deg_20.9/summary.json"}


@pytest.mark.parametrize("argv", [
    ["solve", "fig9"],
    ["solve", "fig9", "--all", "--jobs", "2"],                                # starts in worker processes
    ["sweep", "fig9", "--param", "alpha_deg", "--values", "20.7,20.8,20.9", "--jobs", "2", "--pictures"],
    ["crosscheck", "fig9"],
], ids=["solve", "all-jobs2", "sweep-jobs2", "crosscheck"])
def test_run_json_lists_exactly_the_files_written(tmp_path, argv):
    out = tmp_path / "o"
    rc = main([*argv, "--out", str(out), "--quiet"])
    assert rc in (0, 1)
    assert _record(out)["files"]                                      # something was written
    _assert_record_matches_disk(out)


def test_an_old_run_json_without_checksums_removes_nothing(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.md").write_text("x\n")
    # what earlier versions wrote: the files found by time, the user's among them
    (out / "run.json").write_text(json.dumps({"command": "chute solve fig9", "argv": ["solve", "fig9"],
                                              "state": "complete", "files": ["notes.md", "profile.csv"]}))
    (out / "profile.csv").write_text("an earlier version's profile\n")
    assert main(["solve", "fig9", "--out", str(out), "--quiet"]) == 0
    assert (out / "notes.md").read_text() == "x\n"
    assert not (out / "profile.csv.bak").exists()       # chute's own earlier output: overwritten in place
    assert set(_record(out)["checksums"]) == {"profile.csv", "summary.json", "profile.png"}


def test_a_run_json_chute_did_not_write_stops_the_run(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "run.json").write_text('{"my": "own run log"}\n')
    assert main(["solve", "fig9", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("chute: error: --out = ") and "is not a run record chute wrote" in err
    assert err.count("\n") == 1
    assert (out / "run.json").read_text() == '{"my": "own run log"}\n'
    assert sorted(p.name for p in out.iterdir()) == ["run.json"]


def test_replot_is_recorded_and_removed_by_the_next_run_unless_changed(tmp_path, capsys):
    d = tmp_path / "d"
    assert main(["solve", "fig9", "--out", str(d), "--quiet"]) == 0
    assert main(["plot", str(d), "--quiet"]) == 0
    extra = _record(d)["extra_files"]
    assert set(extra) == {"replot.png"} and extra["replot.png"]["sha256"] == checksum(d / "replot.png")["sha256"]
    # a failing solve into d: the stale replot.png of the state before goes with the rest
    assert main(["solve", "fig9", "--out", str(d), "--guess", "dense", "--no-continuation", "--quiet"]) == 1
    assert not (d / "replot.png").exists() and "extra_files" not in _record(d)
    # a replot.png of the user's is never removed: moved aside when chute plot writes its own ...
    assert main(["solve", "fig9", "--out", str(d), "--quiet"]) == 0
    (d / "replot.png").write_bytes(b"the user's picture")
    capsys.readouterr()
    assert main(["plot", str(d)]) == 0
    assert (d / "replot.png.bak").read_bytes() == b"the user's picture"
    assert "moved aside to replot.png.bak" in capsys.readouterr().err
    # ... and left in place by the next run once changed after chute wrote it
    (d / "replot.png").write_bytes(b"the user's picture, again")
    assert main(["solve", "fig9", "--out", str(d), "--quiet"]) == 0
    assert (d / "replot.png").read_bytes() == b"the user's picture, again"


def test_hidden_folders_are_neither_recorded_nor_removed(tmp_path):
    out = tmp_path / "o"
    rf = RunFolder(out, "chute test", ["test"]).start()
    try:
        (out / ".cache").mkdir()
        runlog.write_text(out / ".cache" / "case.json", "{}")
        runlog.write_text(out / "table.md", "| a |\n")
    finally:
        rec = rf.finish("complete", 0)
    assert rec["files"] == ["table.md"]
    RunFolder(out, "chute test", ["test"]).start().finish("complete", 0)
    assert (out / ".cache" / "case.json").exists() and not (out / "table.md").exists()


def test_a_recorded_write_from_another_process_is_refused(tmp_path):
    rf = RunFolder(tmp_path / "o", "chute test", ["test"]).start()
    try:
        rf.pid = -1                   # as a worker process forked from the command sees it
        with pytest.raises(RuntimeError, match="worker process"):
            runlog.write_text(tmp_path / "o" / "x.txt", "x")
        (tmp_path / "o" / ".cache").mkdir()
        runlog.write_text(tmp_path / "o" / ".cache" / "y.json", "{}")     # the cache: fine from anywhere
    finally:
        rf.pid = os.getpid()
        rf.finish("complete", 0)


def test_an_edit_by_the_package_keeps_the_file_chutes(tmp_path, capsys):
    """validation/dem/compare.py rewrites a section of REPORT.md after chute reproduce wrote it:
    record_edit updates the checksum, so the next run replaces the file instead of moving it
    aside; an edit nobody recorded is still the user's."""
    out = tmp_path / "o"
    assert main(["solve", "fig9", "--out", str(out)]) == 0
    summary = out / "summary.json"
    summary.write_text(summary.read_text() + "\n")
    assert runlog.record_edit(summary, "a tool of the package")
    assert runlog.record_edit(out / "not-listed.txt", "x") is False
    rec = _record(out)
    assert rec["checksums"]["summary.json"] == checksum(summary)
    assert rec["edited"]["summary.json"]["command"] == "a tool of the package"
    capsys.readouterr()
    assert main(["solve", "fig9", "--out", str(out)]) == 0
    assert not (out / "summary.json.bak").exists()
    assert "moved aside" not in capsys.readouterr().err
    # without the record, the same edit is taken for the user's
    summary.write_text(summary.read_text() + "\n")
    assert main(["solve", "fig9", "--out", str(out)]) == 0
    assert (out / "summary.json.bak").exists()
