"""The figures of the hammer test (rigtools.figures.hammer) draw what they document."""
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


def test_figures_of_the_hammer_test():
    lab = VirtualAxis(AxisHardware(axis("x"), drive=Drive()), seed=6)
    test = lab.hammer_test(n_hits=2, record_s=1.0)
    h = hf.plot_hits(test.time, test.force, test.acceleration)
    assert len(h.axes) == 2 and h.lines[0].get_ydata().max() > 150
    frf = hm.frf_h1(test.force, test.acceleration, FS, test.pretrigger_s)
    h = hf.plot_frf(frf, models={"nominal": ([30.0, 60.0], [0.1, 0.1])})
    assert h.axes[1].get_ylabel() == "coherence [-]"
    h = hf.plot_accelerance(axis("x"), 45.0, 0.03, measured=frf)
    assert "45.0 Hz" in h.lines[-1].get_label()
    f, amp = hm.acceleration_spectrum(test.acceleration, FS)
    assert len(hf.plot_spectrum(f, amp, mark_Hz=48.0).texts) == 1
