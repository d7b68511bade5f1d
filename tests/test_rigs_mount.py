"""The book's mount and experiment (rigtools.rigs.mount): the numbers the chapter prints."""
import numpy as np
import pytest

from rigtools.physics.mount import G, stick_level
from rigtools.rigs.mount import BOOK_LEVELS_M_PER_S2, BOOK_MOUNT, book_frequencies


def test_the_book_mount():
    m = BOOK_MOUNT
    assert (m.fn_Hz, m.zeta, m.mass_kg, m.mu_m_per_s2) == (8.0, 0.05, 20.0, 0.4)
    assert m.stiffness_N_per_m / 1e3 == pytest.approx(50.53, abs=0.01)   # 50.5 kN/m, 12.63 per spring
    assert m.damping_Ns_per_m == pytest.approx(100.5, abs=0.1)
    assert m.friction_force_N == pytest.approx(8.0)
    exact, df = stick_level(m.mu_m_per_s2)
    assert exact / G == pytest.approx(0.0408, abs=1e-4) and df == pytest.approx(0.509, abs=1e-3)


def test_the_stepped_sine_protocol():
    f = book_frequencies()
    assert f.size == 23 and f[0] == 3.0 and f[-1] == 24.0
    np.testing.assert_allclose(np.diff(f[3:14]), 0.5)   # dense around the 8 Hz resonance
    assert BOOK_LEVELS_M_PER_S2 == (0.25, 0.5, 1.0, 2.0)
    assert BOOK_LEVELS_M_PER_S2[0] < BOOK_MOUNT.mu_m_per_s2  # the lowest level sticks
