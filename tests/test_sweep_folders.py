"""Sweep value folders never collide: each value has a folder of its own, named as briefly as keeps
the values apart; equal values are refused; the counts printed are the counts written; and
``chute plot`` reads the folders back (bvp_chute.io.saved: value_texts, load_sweep)."""
from __future__ import annotations

import csv

import pytest

from bvp_chute.cli import main
from bvp_chute.io import saved
from bvp_chute.io.saved import value_texts


def test_value_texts_are_percent_g_unless_that_merges_values():
    assert value_texts([20.7, 21.2, 21.7]) == ["20.7", "21.2", "21.7"]
    assert value_texts([0.1, 1e-7, 3.0]) == ["0.1", "1e-07", "3"]
    assert value_texts([20.7000001, 20.7000002]) == ["20.7000001", "20.7000002"]
    assert value_texts([20.7000001, 20.7000002, 21.0]) == ["20.7000001", "20.7000002", "21"]
    a = 0.1 + 0.2
    texts = value_texts([a, 0.3])                   # differ in the 17th digit only
    assert len(set(texts)) == 2 and [float(t) for t in texts] == [a, 0.3]


def test_equal_values_are_named_in_the_error():
    with pytest.raises(ValueError, match=r"^20\.7 given more than once; allowed: distinct values"):
        value_texts([20.7, 21.0, 20.70])


def test_close_values_get_two_folders_and_plot_reads_both(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["sweep", "fig9", "--param", "alpha_deg", "--values", "20.7000001,20.7000002", "--out",
                 str(out)]) == 0
    printed = capsys.readouterr().out
    assert "wrote 2 folder(s)" in printed
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["alpha_deg_20.7000001", "alpha_deg_20.7000002"]
    with open(out / "sweep.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["folder"] for r in rows] == ["alpha_deg_20.7000001", "alpha_deg_20.7000002"]
    sw = saved.load_sweep(out)
    assert sw.values == [20.7000001, 20.7000002]
    assert [p.source for p in sw.profiles] == [str(out / r["folder"]) for r in rows]
    assert all(p.converged for p in sw.profiles)
    assert main(["plot", str(out)]) == 0
    assert "sweep of 2 values" in capsys.readouterr().out


@pytest.mark.parametrize("values", ["20.7,21,20.70", "20:20:3"])
def test_equal_values_exit_2_and_write_nothing(tmp_path, values, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "fig9", "--param", "alpha_deg", "--values", values, "--out", "s"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"chute: error: --values = {values!r}: ") and "given more than once" in err
    assert err.count("\n") == 1 and list(tmp_path.iterdir()) == []


def test_a_sweep_folder_without_the_folder_column_is_still_read(tmp_path):
    out = tmp_path / "s"
    assert main(["sweep", "fig9", "--param", "alpha_deg", "--values", "20.7,20.8", "--out", str(out),
                 "--quiet"]) == 0
    with open(out / "sweep.csv", newline="") as fh:        # as sweeps of earlier versions wrote it
        rows = list(csv.DictReader(fh))
    cols = [c for c in rows[0] if c != "folder"]
    with open(out / "sweep.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    sw = saved.load_sweep(out)
    assert [p.source for p in sw.profiles] == [str(out / "alpha_deg_20.7"), str(out / "alpha_deg_20.8")]
