"""The ``mount`` kind (rigtools.diagnosis.kinds.mount): its refusals, its declared catalogue,
the nominal fit of a planted linear mount, no per-record state, and its decisions on the book's
records."""
from pathlib import Path

import numpy as np
import pytest

from rigtools.diagnosis import NotIdentifiable, diagnose
from rigtools.diagnosis.kinds.mount import CAUSES, Mount
from rigtools.physics.mount import harmonic_balance, transmissibility
from rigtools.records import make_record
from rigtools.rigs.mount import book_frequencies


def _record(f, base, top):
    return make_record("mount", {"f [Hz]": f, "base [m/s^2]": base, "top [m/s^2]": top})


def test_kind_refuses_a_single_frequency():
    f = np.full(10, 8.0)
    with pytest.raises(NotIdentifiable, match="single frequency cannot identify fn_Hz and zeta"):
        Mount().prepare(_record(f, np.ones(10), 3 * np.ones(10)))


def test_kind_refuses_a_narrow_band():
    f = np.linspace(7.5, 9.0, 12)
    with pytest.raises(NotIdentifiable, match="too narrow"):
        Mount().prepare(_record(f, np.ones(12), transmissibility(f, 8.0, 0.05)))


def test_kind_refuses_a_band_beside_the_resonance():
    f = np.linspace(20.0, 40.0, 12)
    with pytest.raises(NotIdentifiable, match="cannot identify fn_Hz and zeta"):
        Mount().prepare(_record(f, np.ones(12), transmissibility(f, 4.0, 0.05)))


def test_kind_refuses_a_mount_that_did_not_move():
    f = np.linspace(3.0, 25.0, 12)
    with pytest.raises(NotIdentifiable, match="did not move"):
        Mount().prepare(_record(f, np.ones(12), np.ones(12) * 1.001))


def test_kind_refuses_zero_amplitudes():
    f = np.linspace(3.0, 25.0, 12)
    top = transmissibility(f, 8.0, 0.05)
    top[4] = 0.0
    with pytest.raises(NotIdentifiable, match="row 5"):
        Mount().prepare(_record(f, np.ones(12), top))


def test_kind_refuses_clipped_readings():
    f = np.linspace(3.0, 25.0, 12)
    top = 10.0 * transmissibility(f, 8.0, 0.05)  # 40 m/s^2 near resonance: beyond +-4 g
    with pytest.raises(NotIdentifiable, match="range"):
        Mount().prepare(_record(f, 10.0 * np.ones(12), top))


def test_kind_says_one_level_cannot_separate_friction():
    f = np.linspace(3.0, 25.0, 12)
    data = Mount().prepare(_record(f, np.ones(12), transmissibility(f, 8.0, 0.05)))
    reason = Mount().not_identifiable("friction-damping", data)
    assert reason and "base levels" in reason
    assert Mount().not_identifiable("second-mode", data) is None


def test_catalogue_ids_and_parameters():
    kind = Mount()
    assert kind.name == "mount" and kind.nominal_parameters == ("fn_Hz", "zeta")
    assert {c: info.names[0] for c, info in kind.causes.items()} == {
        "friction-damping": "mu_m_per_s2", "stiffening-spring": "k3_per_m2s2", "second-mode": "f2_Hz"}
    assert [c.id for c in CAUSES] == list(kind.causes)
    assert [c.extra_parameters for c in CAUSES] == [1, 1, 3]
    # the value that switches each cause off
    assert {p.name: p.no_effect for c in CAUSES for p in c.parameters if p.no_effect is not None} == {
        "mu_m_per_s2": 0.0, "k3_per_m2s2": 0.0, "mass_ratio": 0.0}


def test_nominal_fit_recovers_a_linear_mount():
    f = book_frequencies()
    rng = np.random.default_rng(5)
    top = transmissibility(f, 8.3, 0.07) * (1 + 0.002 * rng.standard_normal(f.size))
    kind = Mount()
    data = kind.prepare(_record(f, np.ones(f.size), top))
    model = kind.fit((), data)
    assert model.parameters["fn_Hz"] == pytest.approx(8.3, rel=1e-3)
    assert model.parameters["zeta"] == pytest.approx(0.07, rel=0.02)


def test_the_kind_keeps_no_per_record_state():
    kind = Mount()
    assert vars(kind) == {}
    f = book_frequencies()
    data = kind.prepare(_record(f, np.ones(f.size), transmissibility(f, 8.0, 0.05)))
    kind.fit((), data)
    assert vars(kind) == {} and ("fit", ()) in data.memo  # the fit of the whole record is kept in the context


def test_a_planted_roll_damper_is_named_with_its_friction():
    # the first-harmonic model itself at three levels: friction is found, with its value, and nothing else
    f = np.tile(np.geomspace(3.0, 25.0, 20), 3)
    base = np.repeat([0.6, 1.2, 2.4], 20)
    top = base * harmonic_balance(f, base, 8.0, 0.04, mu_m_per_s2=0.3).transmissibility
    result = diagnose(_record(f, base, top))
    assert result.causes == ["friction-damping"]
    assert result.findings[0].parameters["mu_m_per_s2"] == pytest.approx(0.3, rel=1e-3)
    assert result.extended_parameters["zeta"] == pytest.approx(0.04, rel=1e-3)
    assert "the measured peak rises from" in result.findings[0].evidence


BOOK_RECORDS = {  # the decisions on the book's records, as printed by chapter 8
    "dashpot": ([], {"fn_Hz": 7.9995, "zeta": 0.12}),
    "roll_damper": (["friction-damping"], {"mu_m_per_s2": 0.3835}),
    "stiffening": (["stiffening-spring"], {"k3_per_m2s2": 2.01e7}),
    "second_mode": (["second-mode"], {"f2_Hz": 17.0, "mass_ratio": 0.15}),
}


@pytest.mark.parametrize("name", sorted(BOOK_RECORDS))
def test_the_book_records(name):
    causes, values = BOOK_RECORDS[name]
    result = diagnose(Path(__file__).resolve().parents[1] / "data" / "mount" / f"{name}.csv")
    assert result.causes == causes
    fitted = {**result.nominal_parameters, **result.extended_parameters}
    for key, value in values.items():
        assert fitted[key] == pytest.approx(value, rel=3e-3), key
