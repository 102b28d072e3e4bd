"""docs/tutorial.md runs as written: its ```python blocks, in order, in one namespace.

The blocks run once (module fixture) in a temporary working directory with stdout captured;
the tests then check the tutorial's answers on the namespace it leaves, and that every
number its prose quotes is in what it printed.

Slow (about 40 s: three multiplicity searches and a branch through a fold): ``python -m pytest
-m slow`` runs it with the other studies.
"""
from __future__ import annotations

import contextlib
import io
import math
import re
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial.md"


def blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", text, flags=re.S | re.M)


def prose(text: str) -> str:
    """The text outside code blocks and picture links."""
    out = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"!\[[^\]]*\]\([^)]*\)", "", out)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    text = TUTORIAL.read_text()
    cwd = tmp_path_factory.mktemp("tutorial")
    ns: dict = {"__name__": "tutorial"}
    buf = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(buf):
        for k, code in enumerate(blocks(text, "python")):
            exec(compile(code, f"{TUTORIAL.name}, python block {k + 1}", "exec"), ns)
    return {"ns": ns, "out": buf.getvalue(), "cwd": cwd, "seconds": time.perf_counter() - t0, "text": text}


def test_blocks_present():
    text = TUTORIAL.read_text()
    assert len(blocks(text, "python")) >= 6
    assert all("chute " in b for b in blocks(text, "bash"))


def test_fig10_reproduces_under_printed_not_derived(run):
    fig10 = run["ns"]["fig10"]
    dense = {r: [s for s in sols if s.status == "converged" and s.state.regime == "dense"]
             for r, sols in fig10.items()}
    for reading in ("printed_wall", "paper_fit"):
        assert len(dense[reading]) == 1 and dense[reading][0].success
        st = dense[reading][0].state
        assert abs(st.height[1e-2] / 14.0 - 1) < 0.05
        assert abs(st.mean_nu[1e-2] / 0.444 - 1) < 0.05
    assert len(dense["derived"]) == 1 and dense["derived"][0].verdict == "near_packed"
    st = dense["derived"][0].state
    assert abs(st.height[1e-2] / 14.0 - 1) > 0.2
    assert st.mean_nu[1e-2] > 0.444 * 1.2
    for reading, sols in fig10.items():      # every reading: a dilute flow too, far taller than 14
        assert any(s.success and s.state.regime == "dilute" and s.state.height[1e-2] > 3 * 14 for s in sols)


def test_fig9_branch_through_fold(run):
    ns = run["ns"]
    states9, branches, arms = ns["states9"], ns["branches"], ns["arms"]
    assert sorted(s.state.regime for s in states9 if s.success) == ["dense", "dilute"]
    assert len(branches) == 1                      # both states on one branch
    br = branches[0]
    assert all(ns["on_branch"](br.points, s) for s in states9)
    assert len(br.folds) == 1 and abs(br.folds[0]["value"] - 19.67) < 0.01
    assert "grows without bound" in br.stop_reason
    assert min(p.value for p in br.points) >= br.folds[0]["value"] - 0.01
    by_state = {a["states"][0]: a for a in arms if a["states"]}
    assert by_state["dense"]["trend"] == "falls" and by_state["dilute"]["trend"] == "rises"
    assert (run["cwd"] / "fig9_branch_slip.png").stat().st_size > 10000


def test_paper_scheme_second_order_and_collocation_more_accurate(run):
    ns = run["ns"]
    paper, order, colloc, floor = ns["paper"], ns["order"], ns["colloc"], ns["floor"]
    ns_sorted = sorted(paper)
    for q in ns["QUANTITIES"]:
        errs = [paper[n][0][q] for n in ns_sorted]
        assert all(b < a for a, b in zip(errs, errs[1:])), (q, errs)
        assert -2.3 < order[q] < -1.7
        assert errs[-1] > 100 * floor
    worst5 = max(ns["rel_err"](ns["as_paper"]).values())
    assert ns["as_paper"].status == "converged" and 1e-5 < worst5 < 1e-3       # "a few parts in ten thousand"
    best5 = max(paper[400][0].values())
    loosest = max(colloc)
    assert all(err < 1e-2 * best5 for tol, (err, _, _) in colloc.items() if tol != loosest)


def test_prose_numbers_are_printed(run):
    """Every decimal the prose quotes (e.g. 14.06, 19.67) is in the tutorial's printed output."""
    words = prose(run["text"])
    quoted = set(re.findall(r"(?<![\w.])\d+\.\d+(?![\w.])", words))
    stated = {"0.444", "0.107", "20.7", "0.414", "0.95", "0.8", "0.5", "2.461", "6.216"}   # the paper's inputs
    out = run["out"]
    missing = [x for x in sorted(quoted - stated) if x not in out]
    assert not missing, f"quoted in the prose but not printed: {missing}"


def test_runs_and_reports_its_time(run):
    # the time is reported, not judged: no clock decides a test (it runs slow under load)
    assert math.isfinite(run["seconds"]) and run["seconds"] > 0
