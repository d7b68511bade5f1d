"""Spectra and tone estimation (thesis Section 4.4).

* :func:`amplitude_spectrum` is the single-sided peak amplitude spectrum of
  (4.47), with zero padding (4.48) when ``pad_factor > 1``.
* :func:`zero_padded_peak` is the thesis's estimator: the largest bin of the
  zero-padded spectrum.
* :func:`estimate_tone` is the maximum-likelihood estimator of one real tone
  with an offset in white Gaussian noise: a coarse search on the zero-padded
  spectrum, then an exact maximisation of the concentrated likelihood
  (the energy the least-squares fit of offset, cosine and sine explains) over
  frequency.  It attains the Cramer-Rao bound above the SNR threshold.
* :func:`fit_harmonics` fits an offset and harmonics of a known fundamental
  by linear least squares.
* :func:`tone_crlb` gives the asymptotic Cramer-Rao bounds (Rife and Boorstyn
  1974; Kay 1993, Example 3.14); :func:`tone_crlb_exact` the exact bounds for
  the actual record length, frequency and phase with an unknown offset, from
  the Fisher information of the real model (Kay 1993, eq. 3.33).
* :func:`tone_monte_carlo` measures the mean squared errors of
  :func:`estimate_tone` and :func:`zero_padded_peak` against the exact bound.

The chapter's figures are drawn by :mod:`rigtools.figures.spectra`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import get_window

__all__ = [
    "ToneEstimate",
    "HarmonicFit",
    "amplitude_spectrum",
    "zero_padded_peak",
    "estimate_tone",
    "fit_harmonics",
    "tone_crlb",
    "tone_crlb_exact",
    "concentrated_likelihood",
    "ToneEfficiency",
    "tone_monte_carlo",
]


@dataclass(frozen=True)
class ToneEstimate:
    """One tone: ``offset + amplitude * cos(2 pi frequency_hz t + phase_rad)``, t from 0.

    Parameters
    ----------
    frequency_hz : float
        The tone's frequency.
    amplitude : float
        Its peak amplitude.
    phase_rad : float
        Its phase at t = 0 (cosine form).
    offset : float
        The constant beside it.
    """

    frequency_hz: float
    amplitude: float
    phase_rad: float
    offset: float = 0.0

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        return self.offset + self.amplitude * np.cos(2 * np.pi * self.frequency_hz * t + self.phase_rad)


@dataclass(frozen=True)
class HarmonicFit:
    """Harmonics k = 1..n of a fundamental: amplitudes, phases (cosine form) and offset.

    Parameters
    ----------
    fundamental_hz : float
        The fundamental.
    amplitudes, phases_rad : ndarray
        Amplitude and phase (cosine form, t = 0 at the first sample) of harmonics 1..n.
    offset : float
        The constant.
    residual_rms : float
        Rms of what the fit leaves.
    """

    fundamental_hz: float
    amplitudes: np.ndarray
    phases_rad: np.ndarray
    offset: float
    residual_rms: float


def _signal(signal, sample_rate_hz, minimum=8):
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"signal must be one-dimensional, got shape {x.shape}")
    if x.size < minimum:
        raise ValueError(f"signal has {x.size} samples; at least {minimum} are needed")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"signal has {np.count_nonzero(~np.isfinite(x))} non-finite samples")
    fs = float(sample_rate_hz)
    if not np.isfinite(fs) or fs <= 0:
        raise ValueError(f"sample_rate_hz must be positive, got {sample_rate_hz!r}")
    return x, fs


def _tone_signal(signal, sample_rate_hz):
    """A signal a tone estimator can work on: as :func:`_signal`, and not constant."""
    x, fs = _signal(signal, sample_rate_hz)
    if np.ptp(x) == 0:
        raise ValueError("signal is constant: it holds no tone, so frequency_hz, amplitude and "
                         "phase_rad cannot be identified")
    return x, fs


def amplitude_spectrum(signal, sample_rate_hz, pad_factor: int = 1, window: str | None = None):
    """Single-sided peak amplitude spectrum, eqs. (4.47)-(4.48).

    With zero padding to ``M = pad_factor * N`` the scaling stays 2|X|/N, as
    the thesis notes.  A ``window`` tapers the record first, scaled by its sum so
    that a tone on a bin still reads its amplitude: side lobes fall faster, the
    main lobe widens.

    Parameters
    ----------
    signal : array_like
        Samples, uniformly spaced.
    sample_rate_hz : float
        Sampling rate.
    pad_factor : int
        Zero padding M / N.
    window : str, optional
        A :func:`scipy.signal.get_window` name such as ``"hann"``.

    Returns
    -------
    (ndarray, ndarray)
        Frequencies in Hz and peak amplitudes.
    """
    x, fs = _signal(signal, sample_rate_hz, minimum=2)
    if int(pad_factor) != pad_factor or pad_factor < 1:
        raise ValueError("pad_factor must be a positive integer")
    n = x.size
    m = int(pad_factor) * n
    if window is None:
        spec = np.abs(np.fft.rfft(x, m)) / n
    else:
        w = get_window(window, n, fftbins=True)
        spec = np.abs(np.fft.rfft(x * w, m)) / w.sum()
    spec[1:] *= 2.0
    if m % 2 == 0:
        spec[-1] /= 2.0  # the Nyquist bin is not doubled
    return np.fft.rfftfreq(m, 1.0 / fs), spec


def zero_padded_peak(signal, sample_rate_hz, pad_factor: int = 8, fmin_hz: float = 0.0):
    """The thesis's estimate: the largest bin of the zero-padded amplitude spectrum above ``fmin_hz``.

    Parameters
    ----------
    signal : array_like
        Samples, uniformly spaced.
    sample_rate_hz : float
        Sampling rate.
    pad_factor : int
        Zero padding M / N (the thesis's 8).
    fmin_hz : float
        Bins at or below it are not searched.

    Returns
    -------
    ToneEstimate
        Frequency, amplitude and phase of the bin, the record's mean as offset.
    """
    x, fs = _tone_signal(signal, sample_rate_hz)
    xm = x - x.mean()
    m = int(pad_factor) * x.size
    spec = np.fft.rfft(xm, m)
    f = np.fft.rfftfreq(m, 1.0 / fs)
    usable = f > max(fmin_hz, 0.0)
    k = np.flatnonzero(usable)[np.argmax(np.abs(spec[usable]))]
    return ToneEstimate(float(f[k]), float(2 * np.abs(spec[k]) / x.size), float(np.angle(spec[k])), float(x.mean()))


def _ls_tone(x, t, f):
    """Least-squares offset, cos and sin at frequency f; returns coefficients and explained energy."""
    w = 2 * np.pi * f * t
    basis = np.column_stack([np.ones_like(t), np.cos(w), np.sin(w)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    fitted = basis @ coef
    return coef, float(fitted @ fitted)


def estimate_tone(signal, sample_rate_hz, fmin_hz: float | None = None, fmax_hz: float | None = None,
                  pad_factor: int = 4) -> ToneEstimate:
    """Maximum-likelihood estimate of one real tone with an offset in white noise.

    Parameters
    ----------
    signal : array_like
        Samples, uniformly spaced from t = 0.
    sample_rate_hz : float
        Sampling rate.
    fmin_hz, fmax_hz : float, optional
        Search band (default: one bin above DC to Nyquist).
    pad_factor : int
        Zero padding of the coarse search.

    Returns
    -------
    ToneEstimate
        Frequency, amplitude, phase (cosine form, t = 0 at the first sample) and offset.

    Notes
    -----
    The log-likelihood of ``c + A cos(w t + phi)`` in white Gaussian noise is,
    up to constants, minus the sum of squared errors; for a fixed frequency the
    offset, ``A cos phi`` and ``-A sin phi`` enter linearly, so the likelihood
    concentrated on the frequency is the energy their least-squares fit
    explains.  Its global maximum lies within a quarter of a DFT bin of the
    largest bin of the zero-padded periodogram (above the SNR threshold, about
    -12 dB per sample for N = 1024); the bounded scalar search and a
    Gauss-Newton polish find it.  The mean squared errors of frequency and
    amplitude then meet the exact Cramer-Rao bound (:func:`tone_crlb_exact`)
    within the Monte-Carlo scatter, from the threshold to noise-free records.
    """
    x, fs = _tone_signal(signal, sample_rate_hz)
    n = x.size
    t = np.arange(n) / fs
    df = fs / n
    lo = df if fmin_hz is None else float(fmin_hz)
    hi = fs / 2 - df / 2 if fmax_hz is None else float(fmax_hz)
    if not 0 < lo < hi <= fs / 2:
        raise ValueError(f"search band {lo:g}-{hi:g} Hz is empty or outside (0, {fs / 2:g}] Hz")
    m = int(pad_factor) * n
    spec = np.abs(np.fft.rfft(x - x.mean(), m))
    f = np.fft.rfftfreq(m, 1.0 / fs)
    band = (f >= lo) & (f <= hi)
    if not np.any(band):
        raise ValueError("search band holds no frequency bin; widen it or lengthen the record")
    k = np.flatnonzero(band)[np.argmax(spec[band])]
    step = fs / m
    a, b = max(lo, f[k] - 1.5 * step), min(hi, f[k] + 1.5 * step)
    res = minimize_scalar(lambda ff: -_ls_tone(x, t, ff)[1], bounds=(a, b), method="bounded",
                          options={"xatol": 1e-10 * fs})
    f_hat = float(res.x)
    (c0, cc, cs), _ = _ls_tone(x, t, f_hat)
    # polish: Gauss-Newton on (f, offset, cos, sin) locates the peak beyond what the
    # function values of the concentrated likelihood can (about sqrt(eps))
    theta = np.array([f_hat, c0, cc, cs])
    for _ in range(3):
        w = 2 * np.pi * theta[0] * t
        cw, sw = np.cos(w), np.sin(w)
        r = x - (theta[1] + theta[2] * cw + theta[3] * sw)
        jac = np.column_stack([2 * np.pi * t * (-theta[2] * sw + theta[3] * cw), np.ones_like(t), cw, sw])
        step, *_ = np.linalg.lstsq(jac, r, rcond=None)
        if not np.all(np.isfinite(step)) or abs(step[0]) > _step_limit(fs, n):
            break
        theta = theta + step
    f_hat, c0, cc, cs = (float(v) for v in theta)
    return ToneEstimate(f_hat, float(np.hypot(cc, cs)), float(np.arctan2(-cs, cc)), float(c0))


def concentrated_likelihood(signal, sample_rate_hz, frequencies_hz):
    """The likelihood of one tone with an offset concentrated on its frequency.

    For each frequency, the energy ``x^T P(f) x`` that the least-squares fit of an
    offset, a cosine and a sine at that frequency explains; maximising it over
    ``f`` is maximising the Gaussian likelihood (:func:`estimate_tone`).  Away
    from 0 and Nyquist it is close to ``N mean(x)^2 + 2 |X(f)|^2 / N``, the
    periodogram of the mean-removed record plus its mean's energy.

    Parameters
    ----------
    signal : array_like
        Samples, uniformly spaced.
    sample_rate_hz : float
        Sampling rate.
    frequencies_hz : array_like
        Frequencies in (0, Nyquist].

    Returns
    -------
    ndarray
        The explained energy at each frequency.
    """
    x, fs = _signal(signal, sample_rate_hz)
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if freqs.ndim != 1 or not np.all(np.isfinite(freqs)) or np.any(freqs <= 0) or np.any(freqs > fs / 2):
        raise ValueError(f"frequencies_hz must be finite and lie in (0, {fs / 2:g}] Hz")
    t = np.arange(x.size) / fs
    return np.array([_ls_tone(x, t, f)[1] for f in freqs])


def _step_limit(fs, n):
    """Largest frequency step the polish may take: a quarter of a DFT bin."""
    return 0.25 * fs / n


def fit_harmonics(signal, sample_rate_hz, fundamental_hz: float, n_harmonics: int = 5) -> HarmonicFit:
    """Linear least-squares fit of an offset and harmonics 1..n of a known fundamental.

    Parameters
    ----------
    signal : array_like
        Samples, uniformly spaced.
    sample_rate_hz : float
        Sampling rate.
    fundamental_hz : float
        The known fundamental, below Nyquist.
    n_harmonics : int
        Harmonics fitted (fewer if they would pass Nyquist).

    Returns
    -------
    HarmonicFit
    """
    x, fs = _signal(signal, sample_rate_hz)
    f0 = float(fundamental_hz)
    if not 0 < f0 < fs / 2:
        raise ValueError(f"fundamental {f0:g} Hz must lie in (0, {fs / 2:g}) Hz")
    n_h = max(1, min(int(n_harmonics), int((fs / 2) // f0)))
    t = np.arange(x.size) / fs
    cols = [np.ones_like(t)]
    for k in range(1, n_h + 1):
        cols += [np.cos(2 * np.pi * k * f0 * t), np.sin(2 * np.pi * k * f0 * t)]
    basis = np.column_stack(cols)
    if x.size <= basis.shape[1]:
        raise ValueError("record too short for the number of harmonics")
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    cc, cs = coef[1::2], coef[2::2]
    resid = x - basis @ coef
    return HarmonicFit(f0, np.hypot(cc, cs), np.arctan2(-cs, cc), float(coef[0]),
                       float(np.sqrt(np.mean(resid**2))))


def tone_crlb(amplitude: float, noise_std: float, n_samples: int, sample_rate_hz: float = 1.0):
    """Cramer-Rao bounds for one real tone in white Gaussian noise (Rife and Boorstyn 1974).

    Parameters
    ----------
    amplitude : float
        The tone's amplitude A.
    noise_std : float
        The white noise's standard deviation sigma.
    n_samples : int
        Record length N.
    sample_rate_hz : float
        Sampling rate.

    Returns
    -------
    dict
        Variance bounds of ``frequency_hz`` (Hz^2), ``amplitude`` and ``phase_rad``,
        valid for frequencies away from 0 and Nyquist.
    """
    a, s, n, fs = float(amplitude), float(noise_std), int(n_samples), float(sample_rate_hz)
    snr = a * a / (2 * s * s)
    var_f_cycles = 12.0 / ((2 * np.pi) ** 2 * snr * n * (n * n - 1))
    return {
        "frequency_hz": var_f_cycles * fs * fs,
        "amplitude": 2 * s * s / n,
        "phase_rad": 2 * (2 * n - 1) / (snr * n * (n + 1)),
    }


def tone_crlb_exact(amplitude: float, noise_std: float, n_samples: int, frequency_hz: float,
                    phase_rad: float = 0.0, sample_rate_hz: float = 1.0, offset: bool = True):
    """Exact Cramer-Rao bounds for one real tone in white Gaussian noise, finite record.

    The model is ``s[n] = c + A cos(2 pi f n T + phi)``, n = 0..N-1, with the
    offset ``c`` unknown (``offset=True``) or known.  The Fisher information
    is ``I = J^T J / sigma^2`` with ``J`` the Jacobian of ``s`` over
    ``(c, A, f, phi)`` (Kay 1993, eq. 3.33); the bounds are the diagonal of its
    inverse.  For frequencies many bins from 0 and Nyquist it tends to the
    asymptotic :func:`tone_crlb`; near them the terms at twice the frequency
    and the offset couple with the tone and the bound grows.

    Parameters
    ----------
    amplitude, noise_std : float
        The tone's amplitude and the noise's standard deviation.
    n_samples : int
        Record length N.
    frequency_hz : float
        The tone's frequency, in (0, Nyquist).
    phase_rad : float
        Its phase at the first sample.
    sample_rate_hz : float
        Sampling rate.
    offset : bool
        The offset is unknown (estimated with the tone).

    Returns
    -------
    dict
        Variance bounds: ``frequency_hz`` (Hz^2), ``amplitude``, ``phase_rad`` (rad^2)
        and, with ``offset``, ``offset``.
    """
    a, s = float(amplitude), float(noise_std)
    n, fs, f = int(n_samples), float(sample_rate_hz), float(frequency_hz)
    for name, v in (("amplitude", a), ("noise_std", s), ("sample_rate_hz", fs)):
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"tone_crlb_exact: {name} must be positive, got {v!r}")
    if n != n_samples or n < 4 + int(offset):
        raise ValueError(f"tone_crlb_exact: n_samples must be an integer of at least {4 + int(offset)}, "
                         f"got {n_samples!r}")
    if not 0 < f < fs / 2:
        raise ValueError(f"tone_crlb_exact: frequency_hz must lie in (0, {fs / 2:g}) Hz, got {f!r}: "
                         "at 0 and Nyquist the phase and the amplitude are not both identifiable")
    t = np.arange(n) / fs
    w = 2 * np.pi * f * t + float(phase_rad)
    cols = [np.cos(w), -a * 2 * np.pi * t * np.sin(w), -a * np.sin(w)]
    names = ["amplitude", "frequency_hz", "phase_rad"]
    if offset:
        cols.insert(0, np.ones(n))
        names.insert(0, "offset")
    jac = np.column_stack(cols)
    # scale the columns before inverting: the frequency column is N^2 times the others
    scale = np.sqrt(np.sum(jac * jac, axis=0))
    fisher = (jac / scale).T @ (jac / scale)
    cov = np.linalg.inv(fisher) / np.outer(scale, scale) * s * s
    return {name: float(cov[i, i]) for i, name in enumerate(names)}


@dataclass(frozen=True)
class ToneEfficiency:
    """Mean squared errors of tone estimators over the exact Cramer-Rao bound.

    ``mse_over_crlb[estimator][parameter]`` is an array over ``snr_db`` of the
    mean over runs of each run's squared error divided by that run's exact
    bound (:func:`tone_crlb_exact`, unknown offset); ``crlb`` holds the mean
    bounds themselves and ``mse`` the mean squared errors, for plotting.

    Parameters
    ----------
    snr_db : ndarray
        The SNRs studied, dB.
    runs : int
        Runs per SNR.
    n_samples : int
        Record length.
    mse_over_crlb, mse, crlb : dict
        The ratios, the mean squared errors and the mean bounds (see above).
    """

    snr_db: np.ndarray
    runs: int
    n_samples: int
    mse_over_crlb: dict
    mse: dict
    crlb: dict

    def worst(self, estimator: str) -> float:
        """Largest ratio over SNR of frequency and amplitude for ``estimator``.

        Parameters
        ----------
        estimator : str
            ``"estimate_tone"`` or ``"zero_padded_peak"``.

        Returns
        -------
        float
        """
        r = self.mse_over_crlb[estimator]
        return float(max(np.max(r["frequency_hz"]), np.max(r["amplitude"])))


def tone_monte_carlo(snr_db, runs: int = 1000, n_samples: int = 1024, seed: int = 0,
                     pad_factor: int = 8, band=(0.01, 0.49)) -> ToneEfficiency:
    """Monte Carlo of :func:`estimate_tone` and :func:`zero_padded_peak` against the exact bound.

    Each run draws a tone of amplitude 1 with a uniform frequency in ``band``
    (cycles per sample, T = 1), a uniform phase and an offset uniform in
    [-1, 1], adds white Gaussian noise of variance ``1 / (2 SNR)``
    (SNR = A^2 / (2 sigma^2), given in dB), and estimates the tone with both
    estimators; the zero-padded peak uses ``M = pad_factor * N``, as the
    thesis's Example 4.3.  Runs are seeded per SNR, so a study is reproducible
    and a longer one extends a shorter.

    Parameters
    ----------
    snr_db : array_like
        SNRs in dB.
    runs : int
        Runs per SNR.
    n_samples : int
        Record length N.
    seed : int
        Master seed.
    pad_factor : int
        Zero padding of :func:`zero_padded_peak`.
    band : (float, float)
        Frequencies drawn, cycles per sample.

    Returns
    -------
    ToneEfficiency
    """
    snrs = np.atleast_1d(np.asarray(snr_db, dtype=float))
    if snrs.ndim != 1 or not np.all(np.isfinite(snrs)):
        raise ValueError("tone_monte_carlo: snr_db must be finite numbers")
    runs, n = int(runs), int(n_samples)
    if runs < 2:
        raise ValueError("tone_monte_carlo: runs must be at least 2")
    lo, hi = (float(b) for b in band)
    if not 0 < lo < hi < 0.5:
        raise ValueError(f"tone_monte_carlo: band {band!r} must lie inside (0, 0.5) cycles per sample")
    t = np.arange(n, dtype=float)
    keys = ("frequency_hz", "amplitude")
    ests = ("estimate_tone", "zero_padded_peak")
    ratio = {e: {k: np.empty(snrs.size) for k in keys} for e in ests}
    mse = {e: {k: np.empty(snrs.size) for k in keys} for e in ests}
    crlb = {k: np.empty(snrs.size) for k in keys}
    for i, snr in enumerate(snrs):
        rng = np.random.default_rng([int(seed), i])
        sigma = np.sqrt(0.5 / 10 ** (snr / 10))
        err = {e: {k: np.empty(runs) for k in keys} for e in ests}
        bound = {k: np.empty(runs) for k in keys}
        for r in range(runs):
            f0, phi, c0 = rng.uniform(lo, hi), rng.uniform(0, 2 * np.pi), rng.uniform(-1, 1)
            x = c0 + np.cos(2 * np.pi * f0 * t + phi) + rng.normal(0.0, sigma, n)
            for e, est in (("estimate_tone", estimate_tone(x, 1.0)),
                           ("zero_padded_peak", zero_padded_peak(x, 1.0, pad_factor=pad_factor))):
                err[e]["frequency_hz"][r] = est.frequency_hz - f0
                err[e]["amplitude"][r] = est.amplitude - 1.0
            b = tone_crlb_exact(1.0, sigma, n, f0, phi)
            for k in keys:
                bound[k][r] = b[k]
        for k in keys:
            crlb[k][i] = np.mean(bound[k])
            for e in ests:
                ratio[e][k][i] = np.mean(err[e][k] ** 2 / bound[k])
                mse[e][k][i] = np.mean(err[e][k] ** 2)
    return ToneEfficiency(snrs, runs, n, ratio, mse, crlb)
