"""The table of data/'s records (rigtools.virtual_rig.datasets): every file named once, every platform record's
maker is the virtual rig's."""
from pathlib import Path

from rigtools.virtual_rig.datasets import DATASETS, STROKE_RIG

DATA = Path(__file__).resolve().parents[1] / "data"


def test_every_record_is_named_once_and_exists():
    paths = [ds.path for ds in DATASETS]
    assert len(paths) == len(set(paths))
    for p in paths:
        assert (DATA / p).exists(), p
    assert all(ds.how and callable(ds.make) for ds in DATASETS)


def test_the_isolation_records_are_the_platforms():
    iso = [ds for ds in DATASETS if ds.path.startswith("platform/isolation_")]
    assert {ds.path for ds in iso} == {f"platform/isolation_{n}.csv" for n in
                                       ("clean", "filter", "saturation", "delay", "resonance", "friction")}
    assert STROKE_RIG.seed == 7
