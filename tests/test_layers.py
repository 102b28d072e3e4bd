"""The package's structure: layers that import one way, no private names across modules, the
options' allowed values stated once, and adding a closure touching only what it should."""
from __future__ import annotations

import ast
import filecmp
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "bvp_chute"
#: Layers, bottom first: a module may import from its own layer's earlier entries and from below.
LAYERS = ["spec", "_generated", "model", "solve", "studies", "io", "reproduce", "cli"]
#: The order inside the solve layer (each imports only from the ones before it).
SOLVE_ORDER = ["options", "problem", "energy", "guess", "solution", "admissibility", "attempt", "continuation",
               "strategy"]


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).with_suffix("")
        yield ".".join(rel.parts), path


def _imports(name, path, source=None):
    """(module imported, names imported) for every import of ``path`` (or of ``source``, its text),
    relative ones resolved."""
    tree = ast.parse(path.read_text() if source is None else source)
    pkg = name.split(".")
    if path.name != "__init__.py":
        pkg = pkg[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + 1]
                if not node.module:               # "from .. import _generated": the names are modules
                    for a in node.names:
                        yield ".".join(base + [a.name]), []
                    continue
                target = ".".join(base + [node.module])
            else:
                target = node.module or ""
                if not target.startswith("bvp_chute"):
                    continue
                target = target[len("bvp_chute."):] if target != "bvp_chute" else ""
            yield target, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("bvp_chute."):
                    yield a.name[len("bvp_chute."):], []


def _layer(modname):
    top = modname.split(".")[0] if modname else ""
    if top in ("", "__init__", "__main__"):
        return len(LAYERS)                    # the package's front door sits above everything
    return LAYERS.index(top)


def test_layers_import_one_way():
    bad = []
    for name, path in _modules():
        me = _layer(name)
        for target, _ in _imports(name, path):         # every import, module level or inside a function
            if _layer(target) > me:
                bad.append(f"{name} imports {target}")
            if name.startswith("solve.") and target.startswith("solve."):
                a, b = name.split(".")[1], target.split(".")[1]
                if a in SOLVE_ORDER and b in SOLVE_ORDER and SOLVE_ORDER.index(b) >= SOLVE_ORDER.index(a):
                    bad.append(f"{name} imports {target} (solve layer order)")
    assert not bad, bad


def test_no_module_takes_a_private_name_from_another():
    bad = [f"{name} takes {n} from {target}" for name, path in _modules() for target, names in _imports(name, path)
           for n in names if n.startswith("_") and n != "_generated"]
    assert not bad, bad


def _cycle(graph: dict):
    """A cycle of the import graph {module: modules it imports} as a list (first == last), or None."""
    names = set(graph)

    def resolve(t):          # "model" means "model.__init__" for the graph
        return t if t in names else (f"{t}.__init__" if f"{t}.__init__" in names else None)

    seen, stack = {}, []

    def visit(n):
        seen[n] = "open"
        stack.append(n)
        for t in graph.get(n, ()):
            r = resolve(t)
            if r is None or r == n:
                continue
            if seen.get(r) == "open":
                return stack[stack.index(r):] + [r]
            if r not in seen:
                found = visit(r)
                if found:
                    return found
        stack.pop()
        seen[n] = "done"
        return None

    for n in sorted(names):
        if n not in seen:
            found = visit(n)
            if found:
                return found
    return None


def test_the_cycle_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert _cycle({"a": {"b"}, "b": {"c.__init__"}, "c.__init__": {"a"}}) == ["a", "b", "c.__init__", "a"]
    assert _cycle({"x": {"m"}, "m.__init__": {"m.y"}, "m.y": {"m"}}) == ["m.__init__", "m.y", "m.__init__"]


def test_no_import_cycle():
    """The package's import graph, every import of every module (inside functions too), is acyclic:
    solve/solution.py imports nothing from io (saving and drawing are io functions)."""
    graph = {name: {t for t, _ in _imports(name, path)} for name, path in _modules()}
    assert "io.results" not in graph["solve.solution"] and "io.plots" not in graph["solve.solution"]
    cycle = _cycle(graph)
    assert cycle is None, " -> ".join(cycle)


def test_every_module_imports_on_its_own():
    """Each module of bvp_chute imported first, in a fresh interpreter state (a cycle that the
    import order hides in the suite shows as an ImportError here)."""
    code = ("import importlib, sys\n"
            "bad = []\n"
            "for name in sys.argv[1:]:\n"
            "    for m in [m for m in sys.modules if m == 'bvp_chute' or m.startswith('bvp_chute.')]:\n"
            "        del sys.modules[m]\n"
            "    try:\n"
            "        importlib.import_module(name)\n"
            "    except Exception as e:\n"
            "        bad.append(f'{name}: {type(e).__name__}: {e}')\n"
            "print('\\n'.join(bad))\n"
            "sys.exit(1 if bad else 0)\n")
    names = ["bvp_chute" + ("." + n.removesuffix(".__init__") if n != "__init__" else "") for n, _ in _modules()
             if n != "__main__"]                     # __main__ runs the command line
    env = {**os.environ, "MPLBACKEND": "Agg"}
    run = subprocess.run([sys.executable, "-c", code, *names], capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stdout + run.stderr


def test_the_library_changes_no_global_matplotlib_state():
    code = ("import matplotlib\nb = matplotlib.get_backend()\nimport bvp_chute, bvp_chute.io.plots, bvp_chute.cli\n"
            "from bvp_chute import BUILTIN, solve\nfrom bvp_chute.io.results import write_solution\n"
            "import tempfile\nwrite_solution(solve(BUILTIN['fig9']), tempfile.mkdtemp())\n"
            "import sys\nsys.exit(0 if matplotlib.get_backend() == b and 'matplotlib.pyplot' not in sys.modules else 1)\n")
    env = {**os.environ, "MPLBACKEND": "svg"}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert run.returncode == 0, run.stdout + run.stderr


def test_a_census_command_imports_no_scipy(tmp_path):
    """``chute census SCENE --holdup LO:HI`` needs no SciPy: the census's integrator takes its tableau
    from the generated ``dop853`` module, the model its expit from the generated coefficients, and every
    SciPy solver (solve_bvp, brentq, the banded solves of the §5 scheme) is imported where it is used.
    SciPy costs some 0.3 s to import, a quarter of the command (issue 20's speed target); numba, when
    the compiled census is on, imports scipy.linalg itself, so the check runs the NumPy census.
    A solve (collocation) does import it: the second half checks that the lazy imports still work."""
    code = ("import sys, io, contextlib\nfrom bvp_chute import cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    rc = cli.main(['census', 'fig9', '--holdup', '0.5:2', '--out', sys.argv[1]])\n"
            "print(' '.join(sorted(m for m in sys.modules if m == 'scipy' or m.startswith('scipy.'))))\n"
            "from bvp_chute import BUILTIN, solve\n"
            "s = solve(BUILTIN['fig9'])\n"
            "print(s.status, 'scipy.integrate' in sys.modules)\n"
            "sys.exit(rc)\n")
    env = {**os.environ, "MPLBACKEND": "Agg", "BVP_CHUTE_JIT": "0"}
    run = subprocess.run([sys.executable, "-c", code, str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=300, env=env)
    assert run.returncode == 0, run.stdout + run.stderr
    scipy_modules, solved = run.stdout.splitlines()
    assert scipy_modules == "", f"a census imported {scipy_modules}"
    assert solved == "converged True", solved
    assert (tmp_path / "out" / "census.png").is_file()


def test_allowed_values_are_stated_once():
    """The scene-file schema's allowed texts are the specs' own; the dataclasses check the same specs."""
    from bvp_chute import ModelOptions, Scene, SolverOptions
    from bvp_chute.io.scenefile import SCHEMA
    from bvp_chute.model.readings import MODEL_FIELDS, SWITCHES
    from bvp_chute.model.scene import FIELDS as SCENE_FIELDS
    from bvp_chute.solve.options import FIELDS as SOLVER_FIELDS
    for table, keys in SCHEMA.items():
        for key, spec in keys.items():
            src = {**SCENE_FIELDS, **MODEL_FIELDS, **SWITCHES, **SOLVER_FIELDS}.get(key)
            if src is not None:
                assert spec.allowed == src.allowed(key), (table, key)
                assert spec.kind == src.kind, (table, key)
    with pytest.raises(ValueError, match="max_continuation_steps = -5 is not valid; allowed: an integer >= 1"):
        SolverOptions(max_continuation_steps=-5)
    with pytest.raises(ValueError, match=r"tol = 0\.5 is not valid; allowed: 1e-14 <= tol <= 0\.1"):
        SolverOptions(tol=0.5)
    with pytest.raises(ValueError, match="radial_distribution"):
        ModelOptions(radial_distribution="percus_yevick")
    with pytest.raises(ValueError, match=r"holdup = 1e\+308 is not valid; allowed: holdup > 0 \(at most 1e\+06"):
        Scene(alpha_deg=20.0, r=0.8, r_w=0.9, holdup=1e308)


def _copy_tree(dst):
    for name in ("bvp_chute", "symbolic"):
        shutil.copytree(ROOT / name, dst / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    return dst


def _generate_in(work):
    """`python -m symbolic generate` in the copy ``work``; checks that nothing outside bvp_chute/_generated
    changed; returns (the environment that imports the copy, the comparison of the generated folders)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(work)
    gen = subprocess.run([sys.executable, "-m", "symbolic", "generate"], cwd=work, env=env, capture_output=True,
                         text=True, timeout=600)
    assert gen.returncode == 0, gen.stderr
    for sub in ("model", "solve", "studies", "io"):
        c = filecmp.dircmp(ROOT / "bvp_chute" / sub, work / "bvp_chute" / sub, ignore=["__pycache__"])
        assert not (c.diff_files or c.left_only or c.right_only), sub
    return env, filecmp.dircmp(ROOT / "bvp_chute" / "_generated", work / "bvp_chute" / "_generated",
                               ignore=["__pycache__"])


THROWAWAY = '''

def throwaway():
    """A throwaway closure for the test: chi = (1 - nu/2)/z, finite for nu -> 0 (chi -> 1)."""
    return (1 - nu / 2) / z


RADIAL_DISTRIBUTIONS["throwaway"] = Closure(throwaway, "a throwaway closure of the test suite")
'''


@pytest.mark.slow
def test_adding_a_closure_touches_one_sympy_function_one_entry_and_the_generated_files(tmp_path):
    """README "How to add a closure": one function and one registry entry in symbolic/closures.py,
    then `python -m symbolic generate`; the numeric package, the scene file and the CLI take it."""
    work = _copy_tree(tmp_path / "work")
    (work / "symbolic" / "closures.py").write_text((work / "symbolic" / "closures.py").read_text() + THROWAWAY)
    env, cmp = _generate_in(work)
    # what changed in the numeric package: the two indexes (the names, and the closures by number for
    # the compiled census) and one new module, nothing else
    assert cmp.right_only == ["chi_throwaway.py"] and cmp.left_only == []
    assert cmp.diff_files == ["__init__.py", "closure_index.py"]
    code = ("from bvp_chute import ModelOptions, BUILTIN, solve, load\n"
            "sc = BUILTIN['fig9'].with_(model=ModelOptions(radial_distribution='throwaway'))\n"
            "s = solve(sc)\n"
            "print(s.status, s.scene.model.variant)\n")
    run = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split()[1] == "throwaway"
    toml = (ROOT / "README.md").read_text().split("```toml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "t.toml").write_text(toml.replace('radial_distribution = "ma_ahmadi"',
                                                  'radial_distribution = "throwaway"'))
    chk = subprocess.run([sys.executable, "-m", "bvp_chute", "check", str(tmp_path / "t.toml")], cwd=work, env=env,
                         capture_output=True, text=True, timeout=120)
    assert chk.returncode == 0 and "throwaway" in chk.stdout, chk.stdout + chk.stderr


THROWAWAY_WALL = '''

T_s, T_d, drag = sp.symbols("T_s T_d drag", positive=True)


def throwaway_conditions(c):
    """A throwaway wall for the test: shear drag nu w u_w, dissipation (1 - r_w^2) nu w^3."""
    Nw = c["G"] * w**2
    slip = sp.solve(sp.Eq(T_s * nu * w * U_W, tan_a * Nw), U_W)[0]
    return Conditions(slip=slip, flux=sp.simplify((tan_a * Nw * U_W - T_d * nu * w**3) / Nw))


WALLS["throwaway"] = Wall(params={"drag": Param(0.0, None, False, False, "a drag coefficient"), "r_w": _R_W},
                          inputs=(drag, Wl.r_w), constants=lambda: {T_s: drag, T_d: 1 - Wl.r_w**2},
                          conditions=throwaway_conditions, source="a throwaway wall of the test suite")
'''


@pytest.mark.slow
def test_adding_a_wall_touches_symbolic_walls_and_the_generated_files(tmp_path):
    """A wall with a parameter of its own: its laws and one registry entry in symbolic/walls.py, then
    `python -m symbolic generate`; the numeric package solves with it and a scene file takes it, and
    nothing outside the generated files changes."""
    work = _copy_tree(tmp_path / "work")
    walls = work / "symbolic" / "walls.py"
    text = walls.read_text()
    cut = text.index("DEFAULT_WALL = ")
    walls.write_text(text[:cut] + THROWAWAY_WALL.lstrip("\n") + "\n\n" + text[cut:])
    env, cmp = _generate_in(work)
    assert cmp.right_only == ["wall_throwaway.py"] and cmp.left_only == []
    # the index and the compiled census's wall index list it; the other modules' banners carry the new
    # input hash of symbolic/walls.py (their code is unchanged)
    changed = set(cmp.diff_files)
    assert {"__init__.py", "wall_index.py", "unsteady.py"} <= changed

    def lines(folder, name):
        return [ln for ln in (folder / "bvp_chute" / "_generated" / name).read_text().splitlines()
                if "INPUT_HASH" not in ln]

    for name in changed - {"__init__.py", "wall_index.py", "unsteady.py"}:
        assert lines(ROOT, name) == lines(work, name), name
    # the unsteady balances hold one function per wall that fixes the slip: the new one's is added, every
    # line of the others' kept in order (the list of walls and the imports of the module grow)
    old, new = lines(ROOT, "unsteady.py"), lines(work, "unsteady.py")
    assert "def wall_throwaway(u, nu, w, S, Pi, K, p, k, closure):" in new
    rest = iter(new)
    assert all(any(ln == m for m in rest) for ln in old if not ln.startswith(("WALLS = ", "from .coefficients import")))
    code = ("import warnings; warnings.simplefilter('ignore')\n"
            "from bvp_chute import BUILTIN, solve\n"
            "from bvp_chute.io.scenefile import loads, to_toml\n"
            "sc = BUILTIN['fig9'].with_wall('throwaway', drag=0.3)\n"
            "assert loads(to_toml(sc)).scene == sc\n"
            "s = solve(sc)\n"
            "print(s.status, s.scene.wall, dict(s.scene.wall_params))\n")
    run = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr
    status, wall = run.stdout.split()[:2]
    assert wall == "throwaway" and status in ("converged", "no_state"), run.stdout
