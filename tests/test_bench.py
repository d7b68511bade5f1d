"""The benchmark runner (rigtools.bench): it finds the repository's benchmarks, runs the ones named,
and refuses unknown names with the list of known ones."""
import sys
import types

import pytest

from rigtools import bench
from rigtools.bench import ROOT, run_benchmarks


def test_the_benchmarks_folder_is_the_repository_s():
    assert (ROOT / "benchmarks").is_dir() and (ROOT / "rigtools").is_dir()
    assert sorted(p.stem for p in (ROOT / "benchmarks").glob("bench_*.py"))


def test_unknown_benchmark_is_refused_naming_the_known_ones():
    known = sorted(p.stem[len("bench_"):] for p in (ROOT / "benchmarks").glob("bench_*.py"))
    with pytest.raises(SystemExit, match="unknown benchmark\\(s\\) nosuch; known: " + ", ".join(known)):
        run_benchmarks(only=["nosuch"])


def test_only_the_named_benchmark_runs(monkeypatch):
    calls = []
    name = sorted(p.stem for p in (ROOT / "benchmarks").glob("bench_*.py"))[0]
    fake = types.ModuleType(f"benchmarks.{name}")
    fake.run = lambda quick: calls.append(quick) or {"figure": 1.5}
    monkeypatch.setitem(sys.modules, f"benchmarks.{name}", fake)
    assert run_benchmarks(quick=True, only=[name[len("bench_"):]]) == {"figure": 1.5}
    assert calls == [True]


def test_a_missing_folder_is_refused(monkeypatch, tmp_path):
    monkeypatch.setattr(bench, "ROOT", tmp_path)
    with pytest.raises(SystemExit, match="benchmarks folder not found"):
        run_benchmarks()
