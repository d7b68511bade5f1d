"""The virtual mount (rigtools.virtual_rig.mount): a linear mount reproduces the closed form,
the roll damper sticks at a low level and transmits more at a high one, refusals, clipped runs."""
import numpy as np
import pytest

from rigtools.physics.mount import transmissibility
from rigtools.rigs.mount import book_frequencies
from rigtools.virtual_rig.mount import VirtualMount


def test_virtual_linear_mount_matches_the_closed_form():
    rec = VirtualMount(fn_Hz=8.0, zeta=0.08, seed=3).stepped_sine(levels_m_per_s2=(1.0,))
    t_db = 20 * np.log10(rec["top"] / rec["base"])
    np.testing.assert_allclose(t_db, 20 * np.log10(transmissibility(rec["f"], 8.0, 0.08)), atol=0.08)
    np.testing.assert_allclose(rec["f"], book_frequencies(), atol=2e-3)
    assert rec.metadata["levels_m_per_s2"] == "1"
    np.testing.assert_allclose(rec["base"], 1.0, rtol=0.12)  # 3 % level scatter


def test_virtual_roll_damper_transmits_more_at_high_level_and_sticks_at_low():
    rig = VirtualMount(fn_Hz=8.0, zeta=0.03, mu_m_per_s2=0.5, seed=4)
    rows = rig.amplitudes([8.0, 8.0], [0.3, 3.0])
    t = rows[:, 2] / rows[:, 1]
    assert t[0] == pytest.approx(1.0, abs=0.03)  # below mu the payload rides with the base
    assert t[1] > 4.0


def test_virtual_mount_refuses_bad_set_points():
    with pytest.raises(ValueError, match="positive"):
        VirtualMount().runs([5.0], [-1.0])
    with pytest.raises(ValueError, match="below"):
        VirtualMount().runs([400.0], [1.0])
    with pytest.raises(ValueError, match="second_mode"):
        VirtualMount(second_mode=(15.0, 1.5, 0.03))


def test_virtual_mount_leaves_out_clipped_runs():
    rec = VirtualMount(fn_Hz=8.0, zeta=0.03, seed=2).stepped_sine([4.0, 6.0, 7.0, 7.5, 8.0, 8.5, 9.0, 10.0, 12.0],
                                                                 (0.5, 3.0))
    assert len(rec) == 17 and "1 run(s)" in rec.metadata["left_out"]  # the one at 8 Hz, 3 m/s^2
    assert rec["top"].max() < 4 * 9.80665
