"""Figures of the spectrum chapter (Agg backend, no display): what they draw is the spectrum."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.figures.spectra import plot_amplitude_spectrum, plot_leakage, plot_tone_efficiency  # noqa: E402
from rigtools.spectra import amplitude_spectrum, tone_monte_carlo  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_amplitude_spectrum_plot_draws_the_spectrum():
    n = np.arange(256)
    x = 1.0 + 0.8 * np.cos(2 * np.pi * 0.25 * n)
    h = plot_amplitude_spectrum(x, 1.0)
    f, a = amplitude_spectrum(x, 1.0)
    np.testing.assert_array_equal(h.lines[0].get_xdata(), f)
    np.testing.assert_array_equal(h.lines[0].get_ydata(), a)
    # the tone on bin 64 reads its amplitude 0.8, the offset 1
    assert a[64] == pytest.approx(0.8, abs=1e-12) and a[0] == pytest.approx(1.0, abs=1e-12)
    padded = plot_amplitude_spectrum(x, 1.0, pad_factor=4, ax=h.ax)
    assert padded.ax is h.ax and len(padded.lines[0].get_xdata()) == 4 * 256 // 2 + 1


def test_leakage_plot_reads_the_dirichlet_kernel():
    h = plot_leakage(0.5, 8, 64)
    bins, padded = h.lines
    # half a bin off, the highest bin reads |sin(pi/2) / (N sin(pi / 2N))| = 0.637 (scalloping;
    # the real tone's image at negative frequency adds a little)
    expected = 1 / (64 * np.sin(np.pi / 128))
    peak = float(np.max(bins.get_ydata()))
    assert peak == pytest.approx(expected, rel=3e-3)
    assert f"{peak:.3f}" in h.texts[0].get_text()
    # the padded spectrum peaks at the tone itself, at the full amplitude
    assert float(np.max(padded.get_ydata())) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError, match="offset_bins"):
        plot_leakage(1.5)


def test_tone_efficiency_plot_draws_the_study():
    study = tone_monte_carlo([10.0, 20.0], runs=5, n_samples=64)
    h = plot_tone_efficiency(study, "amplitude")
    np.testing.assert_array_equal(h.lines[2].get_ydata(), study.crlb["amplitude"])
    with pytest.raises(ValueError, match="parameter"):
        plot_tone_efficiency(study, "phase")
