"""The axis-dynamics kind (rigtools.diagnosis.kinds.axis_dynamics): exact records, refusals, the records in data."""
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import control as ct  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from scipy import signal  # noqa: E402

from rigtools.diagnosis import NotIdentifiable, diagnose  # noqa: E402
from rigtools.diagnosis.kinds.axis_dynamics import AxisDynamics  # noqa: E402
from rigtools.figures.platform import plot_held_out_force  # noqa: E402
from rigtools.figures import hammer as hf  # noqa: E402
from rigtools.physics.axis import screw_over_motor_filter as belt_filter  # noqa: E402
from rigtools.identification import hammer as hm
from rigtools.physics.axis import belt_modes
from rigtools.rigs.platform import axis
from rigtools.physics.conditioning import conditioning
from rigtools.records import make_record  # noqa: E402
from rigtools.virtual_rig.platform_axis import (CLEAN_AXIS, AxisHardware, Drive,  # noqa: E402
                                                PositionController, VirtualAxis, chirp_reference,
                                                friction_from_forces, multisine_reference, traverse_reference)

ROOT = Path(__file__).resolve().parents[1]
TAU = 2 * math.pi
FS = 5000.0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")




def _exact_record(Fc=12.0, F0=-4.0, M=9.0, c=150.0, seconds=6.0, noise=0.5, seed=0):
    t = np.arange(int(seconds * 1000)) / 1000.0
    ref = multisine_reference([0.4, 0.9, 1.7, 2.6], 0.02, seed=seed)
    h = 1e-5
    x = ref(t)
    v = (ref(t + h) - ref(t - h)) / (2 * h)
    a = (ref(t + h) - 2 * x + ref(t - h)) / h ** 2
    rng = np.random.default_rng(seed)
    F = M * a + c * v + Fc * np.sign(v) + F0 + noise * rng.standard_normal(t.size)
    return make_record("axis-dynamics", {"time [s]": t, "force [N]": F, "position [m]": np.round(x / 2e-6) * 2e-6})


def test_belt_filter_gain_and_pole():
    b, a = belt_filter(48.0, 0.865, 0.02, 0.0, 1000.0)
    w, h = signal.freqz(b, a, worN=[0.01, 48.0 * math.sqrt(0.135)], fs=1000.0)
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-6)
    assert abs(h[1]) > 10.0   # the screw side's resonance against the motor


def test_inverse_dynamics_of_an_exact_record():
    result = diagnose(_exact_record())
    assert set(result.causes) == {"coulomb", "force-offset"}
    p = result.extended_parameters
    assert p["M_kg"] == pytest.approx(9.0, rel=0.01)
    assert p["c_Ns_per_m"] == pytest.approx(150.0, rel=0.03)
    assert p["Fc_N"] == pytest.approx(12.0, rel=0.02)
    assert p["F0_N"] == pytest.approx(-4.0, abs=0.1)
    assert not result.unexplained
    h = plot_held_out_force(result)
    assert len(h.lines) == 3


def test_refusals_of_axis_dynamics_records():
    kind = AxisDynamics()
    t = np.arange(1000) / 1000.0
    with pytest.raises(NotIdentifiable, match="too short"):
        kind.prepare(make_record("axis-dynamics", {"time [s]": t, "force [N]": np.sin(t), "position [m]": 1e-3 * t}))
    t = np.arange(3000) / 1000.0
    with pytest.raises(NotIdentifiable, match="does not move"):
        kind.prepare(make_record("axis-dynamics", {"time [s]": t, "force [N]": np.sin(t), "position [m]": np.zeros(3000)}))
    with pytest.raises(NotIdentifiable, match="constant"):
        kind.prepare(make_record("axis-dynamics", {"time [s]": t, "force [N]": np.ones(3000),
                                                   "position [m]": 0.01 * np.sin(TAU * t)}))
    t = np.arange(600) / 100.0
    with pytest.raises(NotIdentifiable, match="200 Hz"):
        kind.prepare(make_record("axis-dynamics", {"time [s]": t, "force [N]": np.sin(t), "position [m]": 0.01 * np.sin(t)}))


def test_causes_the_excitation_cannot_identify_are_named():
    # one direction only: Coulomb friction is an offset
    lab = VirtualAxis(AxisHardware(axis("x"), rigid=True), seed=5)
    rec = lab.record(lambda t: 0.02 * np.asarray(t) + 0.003 * np.sin(TAU * 1.3 * np.asarray(t)), 4.0)
    result = diagnose(rec)
    notes = " ".join(result.notes)
    assert "coulomb not tested" in notes and "10 % in each direction" in notes
    assert "coulomb" not in result.causes and "stribeck" not in result.causes


def test_the_records_of_data_platform():
    x = diagnose(str(ROOT / "data/platform/axis_x.csv"))
    assert {"coulomb", "force-offset"} <= set(x.causes)
    assert x.extended_parameters["F0_N"] == pytest.approx(4.6, abs=0.8)
    belt = diagnose(str(ROOT / "data/platform/axis_belt.csv"))
    assert belt.causes[0] == "belt-resonance"
    assert belt.findings[0].parameters["f_Hz"] == pytest.approx(belt_modes(axis("y"))["locked_motor_Hz"], rel=0.05)
    clean = diagnose(str(ROOT / "data/platform/axis_clean.csv"))
    assert clean.findings == [] and not clean.unexplained
    assert any("belt-resonance not tested" in note for note in clean.notes)   # a 3 Hz multisine cannot show it
    assert clean.nominal_parameters["M_kg"] == pytest.approx(axis("x").effective_mass_kg, rel=0.02)
    assert clean.nominal_parameters["c_Ns_per_m"] == pytest.approx(133.0, rel=0.05)


def test_the_kind_keeps_no_record_on_itself():
    from rigtools.diagnosis.kinds import KINDS
    kind = KINDS["axis-dynamics"]
    diagnose(str(ROOT / "data/platform/axis_clean.csv"))
    assert vars(kind) == {}
    from rigtools.diagnosis.kinds.axis_dynamics import CAUSES
    assert [c.extra_parameters for c in CAUSES.values()] == [1, 1, 2, 1, 1]
    assert {c: i.names for c, i in CAUSES.items()}["belt-resonance"] == ("f_Hz",)
