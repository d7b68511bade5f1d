"""The hidden-effect tests' second routes share no code with what they test.

Each ``tests/planted_<kind>.py`` makes records by two routes: the virtual rig, and a second
route in ``tests/independent_<kind>.py`` written with numpy and scipy alone.  This test reads
the second routes' source and fails if one imports anything from rigtools other than the
record writer (:mod:`rigtools.records`), or anything from the other test helpers.
"""
import ast
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
KINDS = ("stroke", "frame", "servo", "mount", "axis_friction", "axis_dynamics", "isolation")
ALLOWED_ROOTS = {"numpy", "scipy", "math", "dataclasses", "__future__", "typing", "collections", "itertools",
                 "functools", "rigtools"}


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name
        elif isinstance(node, ast.ImportFrom):
            yield ("." * node.level) + (node.module or "")


@pytest.mark.parametrize("kind", KINDS)
def test_second_route_imports_only_numpy_scipy_and_the_record_writer(kind):
    path = TESTS / f"independent_{kind}.py"
    assert path.exists(), f"{path.name} is missing"
    for name in _imports(path):
        root = name.split(".")[0]
        assert root in ALLOWED_ROOTS, f"{path.name} imports {name}"
        if root == "rigtools":
            assert name == "rigtools.records", f"{path.name} imports {name}: only rigtools.records is allowed"


@pytest.mark.parametrize("kind", KINDS)
def test_the_planted_records_use_the_second_route(kind):
    names = set(_imports(TESTS / f"planted_{kind}.py"))
    assert f"independent_{kind}" in names, f"planted_{kind}.py does not use independent_{kind}.py"


def test_the_rule_catches_a_package_import(tmp_path):
    bad = tmp_path / "independent_bad.py"
    bad.write_text("import numpy as np\nfrom rigtools.physics.friction import friction_torque\n")
    assert "rigtools.physics.friction" in set(_imports(bad))
