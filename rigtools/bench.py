"""Benchmark runner: ``python -m rigtools bench [--json]``.

The benchmarks live in the repository's ``benchmarks/`` folder; each module
``bench_*.py`` has ``run(quick) -> dict``.  Figures are ratios measured side by
side in one run (or medians), never absolute targets.
"""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

__all__ = ["run_benchmarks"]

ROOT = Path(__file__).resolve().parents[1]


def run_benchmarks(quick: bool = False, only=None) -> dict:
    """Run every ``benchmarks/bench_*.py`` (or those named in ``only``).

    The benchmark modules are found in the repository's ``benchmarks/`` folder and imported
    by name when run (the one lazy import of the package's top layer: they are scripts of the
    repository, not modules of the package).

    Parameters
    ----------
    quick : bool
        Smaller sizes, for a smoke test.
    only : iterable of str, optional
        Benchmark names (``"kinematics"`` for ``bench_kinematics.py``).

    Returns
    -------
    dict
        Every benchmark's figures by name (ratios or medians).

    Raises
    ------
    SystemExit
        If the folder is missing or a name in ``only`` is unknown.
    """
    folder = ROOT / "benchmarks"
    if not folder.is_dir():
        raise SystemExit(f"benchmarks folder not found at {folder}; run from a clone of the book")
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    results: dict = {}
    paths = sorted(folder.glob("bench_*.py"))
    if only:
        known = {p.stem[len("bench_"):] for p in paths}
        unknown = sorted(set(only) - known)
        if unknown:
            raise SystemExit(f"unknown benchmark(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        paths = [p for p in paths if p.stem[len("bench_"):] in set(only)]
    for path in paths:
        module = importlib.import_module(f"benchmarks.{path.stem}")
        results.update(module.run(quick=quick))
    return results
