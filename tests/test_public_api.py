"""The public surface: ``import rigtools`` gives the documented entry points, and every public
name (a module's ``__all__`` and the package's) has a numpydoc docstring with a Parameters
and/or Returns section (classes: Parameters or Attributes)."""
import importlib
import inspect
import pkgutil
import re

import pytest

import rigtools

ENTRY_POINTS = ("load_record", "diagnose", "catalogue", "estimate_tone", "style", "config")
SUBPACKAGES = ("physics", "rigs", "identification", "design", "virtual_rig", "diagnosis", "figures")


def _modules():
    out = [rigtools]
    for info in pkgutil.walk_packages(rigtools.__path__, "rigtools."):
        if info.name.endswith("__main__"):
            continue
        out.append(importlib.import_module(info.name))
    return out


def _section(doc: str, name: str) -> bool:
    return re.search(rf"^\s*{name}\s*\n\s*-{{3,}}", doc, re.M) is not None


def _public_names():
    seen = {}
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                key = (obj.__module__, obj.__qualname__)
                seen.setdefault(key, (f"{module.__name__}.{name}", obj))
    return sorted(seen.values(), key=lambda t: t[0])


PUBLIC = _public_names()


def test_entry_points():
    for name in ENTRY_POINTS:
        assert name in rigtools.__all__ and hasattr(rigtools, name), name
    for name in SUBPACKAGES:
        assert inspect.ismodule(getattr(rigtools, name)), name
    assert rigtools.diagnose is rigtools.diagnosis.diagnose


def test_there_is_a_public_surface():
    assert len(PUBLIC) > 100


@pytest.mark.parametrize("qualname,obj", PUBLIC, ids=[q for q, _ in PUBLIC])
def test_numpydoc_sections(qualname, obj):
    doc = inspect.getdoc(obj) or ""
    assert doc, f"{qualname} has no docstring"
    if inspect.isclass(obj):
        if issubclass(obj, BaseException):
            return
        assert _section(doc, "Parameters") or _section(doc, "Attributes"), \
            f"{qualname}: a class needs a Parameters or Attributes section"
    else:
        assert _section(doc, "Parameters") or _section(doc, "Returns") or _section(doc, "Yields"), \
            f"{qualname}: a function needs a Parameters and/or Returns section"
