"""The package's architecture, read from its source (ARCHITECTURE.md draws it).

* layers: each unit (a top-level module or a subpackage of ``rigtools``) imports only
  units of its own layer or of layers below it, and the units' import graph has no cycle;
* at most 3 imports of rigtools modules inside functions;
* the diagnosis kinds: no file over 450 lines, at most 80 float literals inside their functions;
* one Stribeck law (one exponential of a speed over a Stribeck speed), the stick rule only
  through :func:`rigtools.physics.friction.stick_rule`, at most one hand-written hold
  discretisation (a matrix exponential outside the gray-box noise model);
* every module has its test module (``rigtools/a/b.py`` -> ``tests/test_a_b.py``).
"""
from __future__ import annotations

import ast
import io
import re
import tokenize
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "rigtools"

#: The layers, bottom first.  A unit may import units of its own layer or below.
LAYERS = [
    ("config",),
    ("records", "experiments", "manifest"),
    ("fit", "spectra"),
    ("physics",),
    ("rigs",),
    ("identification",),
    ("design",),
    ("virtual_rig",),
    ("diagnosis",),
    ("figures",),
    ("chapters",),
    ("widgets",),
    ("cli", "bench"),
    ("__init__", "__main__"),
]
RANK = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}


def _modules():
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        name = ".".join(rel.parts)
        if name.endswith(".__init__"):
            name = name[: -len(".__init__")]
        out[name] = path
    return out


MODULES = _modules()


def _unit(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "__init__"
    return parts[1]


def _resolve(module: str, path: Path, node) -> list[str]:
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if node.level:
        base = package.split(".")
        base = base[: len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    out = []
    for a in node.names:
        full = f"{target}.{a.name}"
        out.append(full if full in MODULES else target)
    return out


def _imports():
    """(importer, imported, inside_function) for every import of a rigtools module."""
    found = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        inner = set()
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, (ast.Import, ast.ImportFrom)):
                        inner.add(id(node))
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _resolve(module, path, node):
                    if target == "rigtools" or target.startswith("rigtools."):
                        found.append((module, target, id(node) in inner))
    return found


IMPORTS = _imports()


def test_every_unit_has_a_layer():
    units = {_unit(m) for m in MODULES}
    assert units <= set(RANK), f"units without a layer in LAYERS: {sorted(units - set(RANK))}"


def test_imports_run_down_the_layers():
    # imports inside functions are the few lazy imports of optional heavy dependencies,
    # counted by test_few_imports_inside_functions
    wrong = sorted({(a, b) for a, b, inner in IMPORTS if not inner and RANK[_unit(b)] > RANK[_unit(a)]})
    assert not wrong, "imports that run up the layers:\n" + "\n".join(f"  {a} -> {b}" for a, b in wrong)


def test_no_cycle_among_units():
    graph = defaultdict(set)
    for a, b, inner in IMPORTS:
        ua, ub = _unit(a), _unit(b)
        if ua != ub and not inner:
            graph[ua].add(ub)
    state = {}

    def visit(u, stack):
        state[u] = 1
        for v in graph[u]:
            if state.get(v) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack + [u, v]))
            if v not in state:
                visit(v, stack + [u])
        state[u] = 2

    for u in list(graph):
        if u not in state:
            visit(u, [])


def test_no_cycle_among_modules():
    graph = defaultdict(set)
    for a, b, inner in IMPORTS:
        if not inner and a != b:
            graph[a].add(b)
    state = {}

    def visit(u, stack):
        state[u] = 1
        for v in graph[u]:
            # a package's __init__ importing its own modules is not a cycle of concepts
            if state.get(v) == 1 and not u.startswith(v + "."):
                raise AssertionError("import cycle: " + " -> ".join(stack + [u, v]))
            if v not in state:
                visit(v, stack + [u])
        state[u] = 2

    for u in list(graph):
        if u not in state:
            visit(u, [])


def test_few_imports_inside_functions():
    inner = sorted({(a, b) for a, b, i in IMPORTS if i})
    assert len(inner) <= 3, "imports of rigtools modules inside functions:\n" + "\n".join(
        f"  {a} -> {b}" for a, b in inner)


KINDS = sorted((PKG / "diagnosis" / "kinds").glob("*.py"))


@pytest.mark.parametrize("path", KINDS, ids=lambda p: p.name)
def test_kind_files_are_small(path):
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= 450, f"{path.name} has {lines} lines"


def _float_literals_in_functions(path: Path) -> list[tuple[int, float]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            for node in ast.walk(fn):
                if isinstance(node, ast.Constant) and isinstance(node.value, float):
                    found.add((node.lineno, node.col_offset, node.value))
    return sorted(found)


def test_few_float_literals_in_the_kinds():
    per_file = {p.name: _float_literals_in_functions(p) for p in KINDS}
    total = sum(len(v) for v in per_file.values())
    assert total <= 80, f"{total} float literals inside the kinds' functions: " + ", ".join(
        f"{k} {len(v)}" for k, v in per_file.items())


def _code_without_strings(path: Path) -> str:
    """The source with strings and comments blanked, so that docstrings do not count."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline):
        if tok.type in (tokenize.STRING, tokenize.COMMENT):
            out.append('""')
        elif tok.type in (tokenize.NEWLINE, tokenize.NL):
            out.append("\n")
        else:
            out.append(tok.string)
        out.append(" ")
    return "".join(out)


def _stribeck_humps(path: Path) -> int:
    """Exponentials whose argument divides by, or multiplies with, a Stribeck speed."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    n = 0
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and node.args:
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name in ("exp", "expm1"):
                names = {x.id for x in ast.walk(node.args[0]) if isinstance(x, ast.Name)}
                names |= {x.attr for x in ast.walk(node.args[0]) if isinstance(x, ast.Attribute)}
                if any(re.fullmatch(r"i?vs\w*|\w*stribeck\w*|v_s\w*", s) for s in names):
                    n += 1
    return n


def test_one_stribeck_law():
    humps = {p.relative_to(ROOT).as_posix(): _stribeck_humps(p) for p in PKG.rglob("*.py")}
    humps = {k: v for k, v in humps.items() if v}
    assert humps == {"rigtools/physics/friction.py": 1}, humps


def test_stick_rule_in_one_place():
    """A module that tracks whether something is stuck decides it with physics.friction.stick_rule."""
    offenders = []
    for p in PKG.rglob("*.py"):
        if p.name == "friction.py" and p.parent.name == "physics":
            continue
        code = _code_without_strings(p)
        if re.search(r"\b(stuck|sticks|stick)\b\s*=", code) and "stick_rule" not in code:
            offenders.append(p.relative_to(ROOT).as_posix())
    assert not offenders, f"modules with their own stick rule: {offenders}"


def test_at_most_one_hand_written_hold():
    calls = []
    for p in PKG.rglob("*.py"):
        if p.name == "graybox.py":
            continue  # the gray-box noise model's Van Loan integrals, not a hold
        code = _code_without_strings(p)
        calls += [p.relative_to(ROOT).as_posix()] * len(re.findall(r"\bexpm\s*\(", code))
    assert len(calls) <= 1, f"matrix exponentials (hand-written holds): {calls}"


def test_every_module_has_its_test_module():
    missing = []
    for name, path in MODULES.items():
        parts = name.split(".")[1:]
        if not parts or path.name in ("__init__.py", "__main__.py"):
            continue
        test = ROOT / "tests" / ("test_" + "_".join(parts) + ".py")
        if not test.exists():
            missing.append(test.relative_to(ROOT).as_posix())
    assert not missing, "modules without a test module:\n" + "\n".join(f"  {m}" for m in missing)
