"""Import hygiene: the layers import one way, with no cycles (imports inside functions included)."""

import ast
import pathlib
import subprocess
import sys

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "yieldphonon"


MODULE_NAMES = ()


def _modules():
    out = {}
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(SRC).with_suffix("")
        name = ".".join(rel.parts)
        if name.endswith(".__init__"):
            name = name[: -len(".__init__")]
        out[name] = path
    return out


def _imports(path, name):
    """Every module imported anywhere in the file (module level and inside functions)."""
    tree = ast.parse(path.read_text())
    found = set()
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([base] if base else []))
            subs = {f"{base}.{a.name}" for a in node.names}
            found |= subs & set(MODULE_NAMES)
            if subs - set(MODULE_NAMES):  # names from the module itself (not only its submodules)
                found.add(base)
    return found


MODS = _modules()
MODULE_NAMES = tuple(MODS)
GRAPH = {m: {i for i in _imports(p, m) if i in MODS and i != m} for m, p in MODS.items()}


def test_no_import_cycles():
    """Tarjan's strongly connected components of the module graph are all single modules."""
    index, low, stack, on, sccs = {}, {}, [], set(), []

    def visit(v, counter=[0]):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            # a package __init__ that re-exports its submodules is not a cycle of the code
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            sccs.append(comp)

    sys.setrecursionlimit(10000)
    for v in GRAPH:
        if v not in index:
            visit(v)
    cycles = [sorted(c) for c in sccs if len(c) > 1]
    assert not cycles, f"import cycles: {cycles}"


@pytest.mark.parametrize("mod", sorted(m for m in MODS if m.startswith("yieldphonon.numeric")))
def test_numeric_imports_nothing_upstream(mod):
    bad = ("yieldphonon.symbolic", "yieldphonon.codegen", "sympy", "matplotlib", "yieldphonon.scenes",
           "yieldphonon.cli", "yieldphonon.reports")
    imported = _imports(MODS[mod], mod)
    assert not [i for i in imported if i.startswith(bad)], f"{mod} imports {sorted(i for i in imported if i.startswith(bad))}"


@pytest.mark.parametrize("mod", sorted(m for m in MODS if m.startswith(("yieldphonon.reports", "yieldphonon.plotting",
                                                                           "yieldphonon.figures"))))
def test_reports_and_the_plotting_base_do_not_import_the_scenes(mod):
    """The scenes draw and the report renders; both take the style, the figure factory and the figure registry
    from the base (yieldphonon.plotting, yieldphonon.figures), so no arrow runs from the report back up to the
    scenes (issue 19). The runner, which writes both, lives in the scenes."""
    imported = _imports(MODS[mod], mod)
    assert not [i for i in imported if i.startswith("yieldphonon.scenes")], f"{mod} imports the scenes"
    if mod in ("yieldphonon.plotting", "yieldphonon.figures"):
        assert not [i for i in imported if i.startswith("yieldphonon.") and i != "yieldphonon.errors"], mod


def _run(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()


def test_numeric_and_its_cli_commands_do_not_import_sympy():
    out = _run(
        "import sys, io, contextlib\n"
        "import yieldphonon as yp\n"
        "m = yp.Model('triangular', 'hertz', h=0.05)\n"
        "yp.omega2(m, [0.1, 0.2], 0.0); yp.lattice_yield(m, 6); yp.continuum_yield(m, precise=True)\n"
        "yp.near_yield(m); yp.stability(yp.Model('fcc', 'hertz', h=0.05))\n"
        "from yieldphonon.cli import main\n"
        "f = io.StringIO()\n"
        "with contextlib.redirect_stdout(f): rc = main(['yield', '--h', '0.05', '--N', '6', '--json'])\n"
        "with contextlib.redirect_stdout(f): rc2 = main(['crystal', '--h', '0.05', '--json'])\n"
        "print(rc, rc2, 'sympy' in sys.modules, 'matplotlib' in sys.modules)"
    )
    assert out == "0 0 False False"


def test_import_is_light():
    out = _run("import sys, yieldphonon, yieldphonon.numeric, yieldphonon.model; "
               "print(sorted(m for m in ('sympy', 'matplotlib', 'scipy', 'mpmath', 'numba', 'lammps') if m in sys.modules))")
    assert out == "[]"


def test_bravais_commands_do_not_import_the_basis_crystals():
    """A command on a Bravais crystal never loads the crystals with a basis (their modules are ~10 ms of start-up);
    ``is_basis_model`` tells the two apart without importing them."""
    out = _run(
        "import sys, io, contextlib\n"
        "from yieldphonon.cli import main\n"
        "f = io.StringIO()\n"
        "with contextlib.redirect_stdout(f), contextlib.redirect_stderr(f):\n"
        "    rcs = [main(['vdos', '--h', '0.05', '--dgamma', '1e-8', '--N', '16', '--json']),\n"
        "           main(['yield', '--h', '0.05', '--json'])]\n"
        "print(rcs, sorted(m for m in sys.modules if 'basis' in m))\n"
        "from yieldphonon.model import BasisModel, Model, is_basis_model\n"
        "print(is_basis_model(Model('triangular', 'hertz', h=0.05)), is_basis_model(BasisModel('hcp', 'hertz', h=0.05)),"
        " is_basis_model('hcp'))"
    )
    assert out.splitlines() == ["[0, 0] []", "False True False"]
