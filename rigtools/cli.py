"""Command line: ``python -m rigtools diagnose|validate|catalogue|bench`` (DESIGN section 6).

A bad record exits 2 with one line on stderr, never a traceback.
"""
from __future__ import annotations

import argparse
import json
import sys

from rigtools.bench import run_benchmarks
from rigtools.diagnosis import NotIdentifiable, catalogue, diagnose
from rigtools.experiments import EXPERIMENTS
from rigtools.records import RecordError, load_record

__all__ = ["main"]


def _fail(message: str) -> int:
    print(" ".join(str(message).split()), file=sys.stderr)
    return 2


def _diagnose(args) -> int:
    try:
        record = load_record(args.record)
        result = diagnose(record)
    except (RecordError, NotIdentifiable) as exc:
        return _fail(exc)
    except ValueError as exc:  # a model cannot be evaluated on this record's values
        return _fail(f"{args.record}: cannot diagnose this record: {exc}")
    if args.json:
        out = result.to_json()
        out["record"] = args.record
        print(json.dumps(out))
    else:
        print(result.report())
    return 0


def _validate(args) -> int:
    try:
        record = load_record(args.record)
    except RecordError as exc:
        return _fail(exc)
    print(f"{args.record}: valid {record.experiment} record, {len(record)} rows, "
          f"columns {', '.join(record.columns)}")
    return 0


def _catalogue(args) -> int:
    cat = catalogue()
    if args.json:
        print(json.dumps(cat))
        return 0
    for name, spec in EXPERIMENTS.items():
        cols = ", ".join(f"{c} [{u}]" for c, u in spec.columns)
        print(f"{name}: {cols}")
        if name in cat:
            print(f"  nominal ({', '.join(cat[name]['nominal'])})")
            for cause, params in cat[name]["causes"].items():
                print(f"  cause {cause} ({', '.join(params)})")
        else:
            print("  (no diagnosis catalogue yet)")
    return 0


def _bench(args) -> int:
    only = [name.strip() for name in args.only.split(",")] if args.only else None
    results = run_benchmarks(quick=args.quick, only=only)
    if args.json:
        print(json.dumps(results))
    else:
        for key, value in results.items():
            print(f"{key}: {value}")
    return 0


def main(argv=None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``python -m rigtools`` (default: ``sys.argv[1:]``):
        ``diagnose RECORD [--json]``, ``validate RECORD``, ``catalogue [--json]`` or
        ``bench [--json] [--quick] [--only NAMES]``.

    Returns
    -------
    int
        The exit code: 0, or 2 for a record that cannot be read or diagnosed (one line
        on stderr, never a traceback).
    """
    parser = argparse.ArgumentParser(prog="python -m rigtools",
                                     description="Records, diagnosis and benchmarks of the rig book.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("diagnose", help="name what the nominal model gets wrong on a record")
    p.add_argument("record")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=_diagnose)
    p = sub.add_parser("validate", help="check a record against the format and its experiment kind")
    p.add_argument("record")
    p.set_defaults(func=_validate)
    p = sub.add_parser("catalogue", help="list experiment kinds and their causes")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_catalogue)
    p = sub.add_parser("bench", help="print the benchmark figures (ratios)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke test")
    p.add_argument("--only", help="comma-separated benchmarks to run (e.g. kinematics,diagnose)")
    p.set_defaults(func=_bench)
    args = parser.parse_args(argv)
    return args.func(args)
