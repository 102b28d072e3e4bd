"""Every command of README.md and docs/tutorial.md runs as written.

The commands are taken from the docs themselves: each line of a ```bash block (its ``#``
comment dropped) and each ``$ `` line of a ```text block, whose following lines are the
output it shows.  Every such command is classified below, ``COMMANDS``: run in the fast suite,
run in the slow one (``-m slow``; each with where its subject is covered fast), or not run here,
with the reason.  A command added to the docs and not classified, or a classified one that the
docs no longer hold, fails ``test_every_documented_command_is_classified``: the list cannot rot.

Each doc's commands run in a fresh temporary working folder holding the scene files the README
defines (its first ```toml block is ``my_scene.toml``; a block whose first line is
``# NAME.toml`` is ``NAME.toml``) and ``validation`` (a link to this checkout's, for the
``python validation/...`` lines), with ``chute`` running this checkout's code.  A command runs
through ``bash -c`` exactly as written, and its exit code is checked: the one the docs give.
The output a ``$ `` example shows is compared line for line where nothing in it depends on the
machine's speed ("exact"); otherwise only the lines that cannot ("stable": the exit code and the
files written), since a solve's wall-clock budgets may end an attempt early on a loaded machine.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ("README.md", "docs/tutorial.md")


@dataclass(frozen=True)
class Run:
    """How one documented command is checked."""

    speed: str                # "fast", "slow" or "skip"
    rc: int | None = 0        # the exit code of the line as written (None: not run)
    why: str = ""             # skip: why not here; slow: where its subject is covered fast
    output: str = ""          # a `$ ` example: "exact" or "stable" (module docstring)


def fast(rc=0, output=""):
    return Run("fast", rc, output=output)


def slow(why, rc=0, output=""):
    return Run("slow", rc, why, output)


def skip(why):
    return Run("skip", None, why)


#: (doc, command) -> how it is checked, in the order the docs give them
COMMANDS = {
    ("README.md", 'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[fast]" && chute solve fig9 --out out'):
        skip("makes a virtual environment and installs the package: what CI does before the suite; its chute "
             "solve fig9 is test_cli.py's and test_cli_runs.py's first command"),
    ("README.md", 'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" && python -m pytest'):
        skip("installs the package and runs this suite: what CI does"),
    ("README.md", 'chute check bad_scene.toml; echo "exit $?"'): fast(output="exact"),
    ("README.md", "chute solve my_scene.toml --out out"): fast(),
    ("README.md", "chute check my_scene.toml"): fast(),
    ("README.md", "chute sweep fig9 --param alpha_deg --values 20.7:21.7:3 --out sweep"): fast(),
    ("README.md", "chute crosscheck fig10 --out xc"):
        slow("two solvers on figure 10 (several seconds); the §5 scheme against collocation: test_paper_scheme.py"),
    ("README.md", "chute branch fig9 --param alpha_deg --range 19:23 --guess dense --reading printed_wall --out br"):
        slow("a branch through a fold (about 25 s); test_cli.py::test_branch_without_a_start_says_which_start_has_a_"
             "state runs it without --reading printed, and test_plots.py a short branch"),
    ("README.md", "chute solve fig9 --all --out all"):
        slow("the multiplicity search (several seconds); test_plots.py::test_solve_all_writes_states_csv_and_a_"
             "combined_figure runs it in process"),
    ("README.md", "chute census fig9 --holdup 0.1:20 --out census"):
        slow("the census of a whole scene (several seconds); test_census_cli.py runs chute census fig9 in process"),
    ("README.md", "chute stability fig10 --out stab"):
        slow("the census and three grids' spectra of two states (several seconds); test_stability.py runs "
             "chute stability fig10 in process"),
    ("README.md", "chute census fig9 --out census"):
        slow("the census at a holdup and the range drawn; test_census_cli.py runs it in process"),
    ("README.md", "chute census fig9 --holdup 0.1:20 --out census20"):
        slow("as chute census fig9 --holdup 0.1:20 above; test_census.py checks its folds and ends"),
    ("README.md", "chute census fig11_alpha18 --reading printed_wall --holdup 8 --out c11"):
        slow("test_census.py::test_the_states_a_multistart_search_found_at_figure_11"),
    ("README.md", "chute census fig11_alpha17 --reading printed_wall --height 20 --out c17"):
        slow("a height census; test_solver.py::test_height_target_end_to_end runs it through solve; exit 1: "
             "its one state at H(1e-2) = 20 is a near-packed column (holdup 12.75), not a flow", rc=1),
    ("README.md", "chute stability fig10 --out stab10"):
        fast(),
    ("README.md", "chute branch fig10 --param holdup --range 6:9 --out br10"):
        slow("a branch of 46 points, each with its spectrum (over a minute); test_stability.py checks the "
             "exchange of stability at both folds and test_branch.py the branch itself"),
    ("README.md", "chute plot out"): fast(),
    ("README.md", "chute plot out sweep --out both.png"): fast(),
    ("README.md", "chute scenes"): fast(),
    ("README.md", "chute scenes fig14_mu0.2 > fig14.toml"): fast(),
    ("README.md", "chute report --out report"):
        slow("builds the derivation report (SymPy); test_report.py builds and checks it"),
    ("README.md", "chute reproduce fig10 --out rep"):
        slow("every reading's states of figure 10; test_reproduce.py checks the groups"),
    ("README.md", "chute reproduce lattice --out validation/results --jobs 2"):
        skip("22 min on two cores (validation/results/lattice.md); test_lattice.py checks the merging, the pruning, "
             "the ranking and a rerun"),
    ("README.md", "chute reproduce lattice --reduced --out validation/results --jobs 2"):
        skip("writes into validation/results (the committed whole lattice); test_lattice.py checks it in small"),
    ("README.md", "chute reproduce lattice --reduced --numbers meannu_fig9,meannu_fig10 --out lat --jobs 2"):
        slow("192 models of figures 9-10; test_lattice.py checks merging, pruning, ranking and a rerun fast"),
    ("README.md", "chute reproduce all --out validation --jobs 2"):
        skip("28 min on two cores (cold); test_reproduce.py::test_reproduce_all (slow) builds the same report"),
    ("README.md", "chute bench --out bench"):
        slow("the work-precision study, about 2 min; the tutorial's chute bench --quick is its one-state run"),
    ("README.md", "chute extremes --out ext"):
        slow("the robustness grid, about 1.5 min; test_cli_runs.py runs its start (Ctrl-C)"),
    ("README.md", 'chute solve fig14_mu0.2 --out out14; echo "exit $?"'):
        slow("the census of a height without a state (a few seconds); test_cli.py::test_no_flow_exits_1_and_still_"
             "writes_the_summary and ::test_a_long_failure_message_is_wrapped_on_the_terminal_and_whole_in_the_"
             "summary; no clock enters the census, so its output is compared line for line", output="exact"),
    ("README.md", "python validation/benchmark_solver.py"): slow("solve times; tests/test_solver.py solves the cases"),
    ("README.md", "python validation/convergence_collocation.py"):
        slow("truncation and tolerance studies; test_solver.py checks truncation and tolerance"),
    ("README.md", "python validation/readings_vs_paper_pairs.py"):
        slow("every reading against the paper's pairs; test_reproduce.py checks the stated numbers"),
    ("README.md", "python validation/readings_solvability.py"):
        slow("which cases flow, per reading; test_reproduce.py"),
    ("README.md", "python validation/bulk_forms.py"):
        slow("the bound and the census under the printed bulk forms; test_switches.py checks the bound's switch"),
    ("README.md", "python validation/census_vs_starts.py"):
        slow("the census against the starts on 81 cases (about 8 min); test_census.py checks the states it found"),
    ("README.md", "python validation/census_convergence.py"):
        slow("the census's convergence; test_census.py checks the start against a smaller epsilon"),
    ("README.md", "python validation/dense_frictional_cases.py"):
        slow("the energy budgets of figures 3-5; test_energy.py"),
    ("README.md", "python validation/paper_scheme_report.py"):
        slow("the §5 scheme's fixed points; test_paper_scheme.py"),
    ("README.md", "python validation/paper_scheme_grid_refinement.py"):
        slow("the §5 scheme's order; test_paper_scheme.py"),
    ("docs/tutorial.md", "chute solve fig10 --all --reading printed_wall --out fig10_printed"):
        slow("the tutorial's (a), test_tutorial.py (slow) and test_plots.py's solve --all"),
    ("docs/tutorial.md", "chute solve fig10 --all --reading derived --out fig10_derived"):
        slow("the tutorial's (a), test_tutorial.py (slow) and test_plots.py's solve --all"),
    ("docs/tutorial.md", "chute reproduce fig10 --out rep10"): slow("test_reproduce.py checks the groups"),
    ("docs/tutorial.md", "chute solve fig9 --all --reading printed_wall --out fig9_printed"):
        slow("the tutorial's (b); test_plots.py's solve --all"),
    ("docs/tutorial.md", "chute branch fig9 --param alpha_deg --range 19.2:22.6 --guess dense --reading printed_wall "
                         "--out branch9"):
        slow("the tutorial's (b) follows the same branch; test_plots.py a short one"),
    ("docs/tutorial.md", "chute crosscheck fig9 --out xc9"): slow("test_paper_scheme.py"),
    ("docs/tutorial.md", "chute bench --quick --out bench"): slow("the workprecision study's one state"),
}


@dataclass(frozen=True)
class Command:
    doc: str
    line: str
    shown: tuple = ()         # the output a `$ ` example shows


def _code(line: str) -> str:
    """A shell line without its trailing ``# comment`` (a ``#`` inside quotes is kept)."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].strip()
    return line.strip()


def _blocks(text: str):
    return re.findall(r"^```(\w*)\n(.*?)^```", text, flags=re.S | re.M)


def documented() -> list[Command]:
    """Every command of the docs, in order."""
    out = []
    for doc in DOCS:
        for lang, body in _blocks((ROOT / doc).read_text()):
            lines = body.splitlines()
            if lang == "bash":
                out += [Command(doc, _code(ln)) for ln in lines if _code(ln)]
            elif lang == "text":
                starts = [i for i, ln in enumerate(lines) if ln.startswith("$ ")]
                for i, j in zip(starts, starts[1:] + [len(lines)]):
                    out.append(Command(doc, lines[i][2:].strip(), tuple(lines[i + 1:j])))
    return out


def scene_files() -> dict:
    """The scene files the README defines: name -> text."""
    tomls = [body for lang, body in _blocks((ROOT / "README.md").read_text()) if lang == "toml"]
    files = {"my_scene.toml": tomls[0]}
    for body in tomls[1:]:
        m = re.match(r"# (\S+\.toml)\n", body)
        if m:
            files[m.group(1)] = body
    return files


def test_every_documented_command_is_classified():
    found = [(c.doc, c.line) for c in documented()]
    unclassified = [k for k in found if k not in COMMANDS]
    stale = [k for k in COMMANDS if k not in found]
    assert not unclassified, f"documented commands with no entry in COMMANDS: {unclassified}"
    assert not stale, f"COMMANDS entries the docs no longer hold: {stale}"
    assert len(found) == len(set(found)), "a command documented twice: give one entry per line"
    for key, run in COMMANDS.items():
        assert run.speed in ("fast", "slow", "skip") and (run.speed == "fast" or run.why), key
    shown = {(c.doc, c.line) for c in documented() if c.shown}
    assert {k for k, r in COMMANDS.items() if r.output} == shown       # every example's output is checked


def test_every_fenced_block_names_its_language():
    """A block without a language would hide its commands from this test."""
    for doc in DOCS:
        fences = re.findall(r"^```(\S*)", (ROOT / doc).read_text(), flags=re.M)
        openings = fences[::2]
        assert all(openings), f"{doc}: a ``` block without a language"


def _workdir(tmp: Path) -> dict:
    """A fresh folder with the README's scene files, ``validation`` and a ``chute`` of this checkout;
    returns the environment to run the commands in."""
    for name, text in scene_files().items():
        (tmp / name).write_text(text)
    (tmp / "validation").symlink_to(ROOT / "validation", target_is_directory=True)
    bin_dir = tmp / ".bin"
    bin_dir.mkdir()
    shim = bin_dir / "chute"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m bvp_chute "$@"\n')
    shim.chmod(0o755)
    path = os.pathsep.join([str(bin_dir), str(Path(sys.executable).parent), os.environ.get("PATH", "")])
    return {**os.environ, "PATH": path, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
            "COLUMNS": "100"}


def _run(cmd: Command, cwd: Path, env: dict, timeout=1800):
    return subprocess.run(["bash", "-c", cmd.line], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)


def _check(cmd: Command, p):
    run = COMMANDS[(cmd.doc, cmd.line)]
    assert p.returncode == run.rc, f"{cmd.line}: exit {p.returncode}, the docs give {run.rc}\n{p.stdout}{p.stderr}"
    assert "Traceback" not in p.stderr, p.stderr
    if not run.output:
        return
    printed = p.stdout.splitlines() + p.stderr.splitlines()
    shown = list(cmd.shown)
    if run.output == "exact":
        # an error example prints on stderr and its echo on stdout: compared as a terminal shows them
        got = p.stderr.splitlines() + p.stdout.splitlines()
        assert got == shown, f"{cmd.line}: prints\n" + "\n".join(got) + "\nthe docs show\n" + "\n".join(shown)
    else:
        stable = [ln for ln in shown if ln.startswith(("exit ", "  wrote ")) or ln.startswith("  no steady")]
        assert stable and [ln for ln in printed if ln in stable] == stable, (printed, stable)
        assert all(len(ln) <= 100 for ln in printed), "messages are wrapped to 100 columns"


def _commands(speed):
    return [c for c in documented() if COMMANDS.get((c.doc, c.line), Run("?")).speed == speed]


@pytest.fixture(scope="module")
def fast_runs(tmp_path_factory):
    """The fast commands of each doc in one fresh folder per doc: first those that write, side by
    side (each is mostly interpreter start-up), then ``chute plot``, which draws what they wrote."""
    results = {}
    for doc in DOCS:
        cwd = tmp_path_factory.mktemp(Path(doc).stem)
        env = _workdir(cwd)
        mine = [c for c in _commands("fast") if c.doc == doc]
        for wave in ([c for c in mine if not c.line.startswith("chute plot")],
                     [c for c in mine if c.line.startswith("chute plot")]):
            with ThreadPoolExecutor(max_workers=3) as pool:
                for c, p in zip(wave, pool.map(lambda c: _run(c, cwd, env, timeout=300), wave)):
                    results[(c.doc, c.line)] = (c, p, cwd)
    return results


@pytest.mark.parametrize("key", [(c.doc, c.line) for c in _commands("fast")], ids=lambda k: k[1][:60])
def test_fast_commands_run_as_written(fast_runs, key):
    cmd, p, _ = fast_runs[key]
    _check(cmd, p)


def test_the_fast_commands_wrote_what_the_docs_say(fast_runs):
    cwd = fast_runs[("README.md", "chute plot out")][2]
    assert (cwd / "out" / "replot.png").read_bytes()[:4] == b"\x89PNG"
    assert (cwd / "both.png").read_bytes()[:4] == b"\x89PNG"
    assert (cwd / "fig14.toml").read_text().startswith("# Built-in scene fig14_mu0.2")
    assert sorted(p.name for p in (cwd / "sweep").glob("alpha_deg_*")) == ["alpha_deg_20.7", "alpha_deg_21.2",
                                                                          "alpha_deg_21.7"]


@pytest.mark.slow
@pytest.mark.parametrize("key", [(c.doc, c.line) for c in _commands("slow")], ids=lambda k: k[1][:60])
def test_slow_commands_run_as_written(tmp_path, key):
    cmd = next(c for c in documented() if (c.doc, c.line) == key)
    env = _workdir(tmp_path)
    _check(cmd, _run(cmd, tmp_path, env))
