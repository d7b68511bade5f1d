"""The natural frequencies of one axis: the hammer test (paper Section IV.B, Figs. 7-8) and encoder records.

The hammer test gives the FRF, prevalent frequency, belt stiffness and damping; at the end of
the module are the tools of the inverse dynamics of a position-controlled axis (the
``axis-dynamics`` kind): derivatives of encoder readings, the band they resolve, a fractional
delay and the reversals.

A dynamometric hammer hits the upper base; its load cell measures the force
F(t), the upper base's accelerometer the response a(t).  From several hits:

* the **H1 estimate** of the accelerance, H1(f) = sum_i conj(F_i) A_i / sum_i |F_i|^2,
  with the **coherence** gamma^2 = |sum conj(F_i) A_i|^2 / (sum |F_i|^2 sum |A_i|^2),
  and the variance of H1, |H|^2 (1 - gamma^2) / (2 n gamma^2) for n hits
  (Ljung 1999, Sec. 6.4, for the spectral estimates); the force window keeps the
  load cell's noise between blows out;
* the accelerometer's own **spectrum** (Fig. 8), the peak amplitude spectrum of
  :func:`rigtools.spectra.amplitude_spectrum`;
* the correction by the sensor's known transfer function (the paper measured
  its signal conditioning, Section V.A), :func:`correct_sensor`;
* the **prevalent frequency**: the largest resolved peak of |H| in a band, refined
  by a parabola through the log-magnitudes of three bins;
* the **belt stiffness** it implies with the known inertias: for the free-free
  mode of the two-inertia axis (motor torque-free),
  omega^2 = k_t (1/J* + 1/J_m*), so k_t = omega^2 / (1/J* + 1/J_m*);
* the **modal damping**, by the half-power bandwidth, zeta = (f_2 - f_1) / (2 f_0),
  and by a modal fit of one mode with a residual, H(s) = R_0 + A s^2 / (s^2 + 2 zeta
  w_0 s + w_0^2), weighted by the variance of H1 (nonlinear least squares in w_0 and
  zeta with R_0 and A solved inside); the fit also weighs the inertias: R_0 -> 1/M
  below the mode (the whole axis) and R_0 + A -> 1/M* above it (the screw side);
* the **anti-resonance** f_a below the peak, where the motor side resonates alone on the
  belt, f_a^2 = k_t / J_m* / (2 pi)^2: with f_0 it gives the inertia ratio without
  any mass, J_m*/J* = (f_0/f_a)^2 - 1.

Uncertainties of the peak and the half-power damping come from a parametric
bootstrap of H1 with its variance (seeded, so the numbers are reproducible); those
of the modal fit from its Jacobian.  Records whose peak is not resolved (a peak on
the edge of the band, fewer than three bins inside the half-power band, low
coherence at the peak, no peak above the residual) are refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy import signal
from scipy.optimize import least_squares

from rigtools.physics.axis import AxisParameters, axis_state_space
from rigtools.spectra import amplitude_spectrum

__all__ = ["HammerError", "FRF", "Peak", "Damping", "ModalFit", "frf_h1", "acceleration_spectrum",
           "correct_sensor", "prevalent_frequency", "antiresonance", "half_power_damping", "modal_fit",
           "belt_stiffness", "inertia_ratio", "model_accelerance", "linearised_modes", "five_point_derivative",
           "encoder_band_Hz", "fractional_delay", "reversals", "near_reversals"]

_TAU = 2.0 * math.pi


class HammerError(ValueError):
    """A hammer-test record that cannot give what was asked; the message says why."""


@dataclass(frozen=True)
class FRF:
    """An accelerance estimate: H [(m/s^2)/N] at ``frequency_Hz`` with its coherence and variance.

    Parameters
    ----------
    frequency_Hz : ndarray
        The frequency grid.
    H : ndarray
        The complex accelerance there.
    coherence : ndarray
        The coherence of the hits.
    variance : ndarray
        The variance of H.
    n_hits : int
        Hits averaged.
    pad_factor : int
        The zero-padding factor of the grid.
    """

    frequency_Hz: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    variance: np.ndarray
    n_hits: int
    pad_factor: int = 1

    @property
    def magnitude(self) -> np.ndarray:
        """|H|."""
        return np.abs(self.H)

    @property
    def bin_Hz(self) -> float:
        """Spacing of the frequency grid."""
        return float(self.frequency_Hz[1] - self.frequency_Hz[0])

    @property
    def resolution_Hz(self) -> float:
        """1 / record length: the spacing of independent bins (the grid is finer if padded)."""
        return self.bin_Hz * self.pad_factor


@dataclass(frozen=True)
class Peak:
    """The prevalent frequency: the refined peak of |H| with its standard deviation.

    Parameters
    ----------
    frequency_Hz, std_Hz : float
        The refined peak and its bootstrap standard deviation.
    magnitude : float
        |H| there.
    index : int
        The grid's bin of the peak.
    coherence : float
        The coherence there.
    """

    frequency_Hz: float
    std_Hz: float
    magnitude: float
    index: int
    coherence: float


@dataclass(frozen=True)
class Damping:
    """A modal damping ratio by half power: the crossings f_1 < f_0 < f_2 of |H|_max / sqrt 2.

    Parameters
    ----------
    zeta, std : float
        The damping ratio and its bootstrap standard deviation.
    f1_Hz, f2_Hz : float
        The half-power crossings.
    """

    zeta: float
    std: float
    f1_Hz: float
    f2_Hz: float


@dataclass(frozen=True)
class ModalFit:
    """One mode with a residual, H = R_0 + A s^2 / (s^2 + 2 zeta w_0 s + w_0^2), fitted on a band.

    Calling it evaluates H at frequencies [Hz].

    Parameters
    ----------
    frequency_Hz, zeta : float
        The mode's natural frequency and damping ratio.
    residue : complex
        A.
    residual : complex
        R_0.
    std_frequency_Hz, std_zeta : float
        Their standard errors.
    band_Hz : tuple
        The band fitted.
    chi2_per_dof : float
        The weighted residual's chi^2 per degree of freedom.
    """

    frequency_Hz: float
    zeta: float
    residue: complex            # A
    residual: complex           # R_0
    std_frequency_Hz: float
    std_zeta: float
    band_Hz: tuple
    chi2_per_dof: float

    def __call__(self, f_Hz) -> np.ndarray:
        s = 1j * _TAU * np.asarray(f_Hz, dtype=float)
        w0 = _TAU * self.frequency_Hz
        return self.residual + self.residue * s ** 2 / (s ** 2 + 2 * self.zeta * w0 * s + w0 ** 2)

    @property
    def mass_below_kg(self) -> float:
        """1 / Re R_0: the mass the blow meets below the mode (the whole axis)."""
        return float(1.0 / self.residual.real)

    @property
    def mass_above_kg(self) -> float:
        """1 / Re (R_0 + A): the mass it meets above the mode (the screw side alone)."""
        return float(1.0 / (self.residual + self.residue).real)


def _hits(x, name, caller):
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2:
        raise HammerError(f"{caller}: {name} must be one record or an array of records (hits x samples), "
                          f"got shape {np.shape(x)}")
    if not np.all(np.isfinite(a)):
        raise HammerError(f"{caller}: {name} holds non-finite values")
    return a


def frf_h1(force, acceleration, sample_rate_Hz: float, pretrigger_s: float = 0.0,
           force_window_s: float | None = 0.005, pad_factor: int = 1) -> FRF:
    """The H1 accelerance of hits (rows of ``force`` [N] and ``acceleration`` [m/s^2]).

    ``force_window_s``: the force is kept from the start of the record to ``pretrigger_s +
    force_window_s`` (a rectangular force window with a short cosine taper) and set to its
    pre-trigger mean elsewhere, so that the load cell's noise after the blow does not enter
    the estimate; None keeps it all.  ``pad_factor`` > 1 zero-pads each record to that many
    times its length: the spectra are then interpolated between the record's own bins (valid when
    the response has died out within the record), which refines a peak without adding resolution.

    Parameters
    ----------
    force, acceleration : array_like
        One hit or hits x samples [N], [m/s^2].
    sample_rate_Hz : float
        The sample rate.
    pretrigger_s : float
        The record's time before the blow.
    force_window_s : float or None
        The force window's length after the pre-trigger (None: no window).
    pad_factor : int
        Zero-padding factor.

    Returns
    -------
    FRF
    """
    caller = "frf_h1"
    f = _hits(force, "force", caller)
    a = _hits(acceleration, "acceleration", caller)
    if f.shape != a.shape:
        raise HammerError(f"{caller}: force {f.shape} and acceleration {a.shape} differ in shape")
    if not sample_rate_Hz > 0:
        raise HammerError(f"{caller}: sample_rate_Hz must be positive")
    n = f.shape[1]
    if n < 64:
        raise HammerError(f"{caller}: {n} samples a hit are too few for a spectrum (64 at least)")
    if np.any(np.ptp(f, axis=1) == 0):
        raise HammerError(f"{caller}: a hit with a constant force: nothing excited the axis")
    if force_window_s is not None:
        t = np.arange(n) / sample_rate_Hz
        end = pretrigger_s + force_window_s
        taper = max(force_window_s * 0.2, 2.0 / sample_rate_Hz)
        w = np.clip((end + taper - t) / taper, 0.0, 1.0)
        w = 0.5 * (1 - np.cos(np.pi * w))
        pre = t < pretrigger_s
        base = f[:, pre].mean(axis=1, keepdims=True) if pre.any() else 0.0
        f = base + (f - base) * w
    if int(pad_factor) != pad_factor or pad_factor < 1:
        raise HammerError(f"{caller}: pad_factor must be a positive integer")
    m = int(pad_factor) * n
    F = np.fft.rfft(f, m, axis=1)
    A = np.fft.rfft(a, m, axis=1)
    freq = np.fft.rfftfreq(m, 1.0 / sample_rate_Hz)
    sfa = np.sum(np.conj(F) * A, axis=0)
    sff = np.sum(np.abs(F) ** 2, axis=0)
    saa = np.sum(np.abs(A) ** 2, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        H = np.where(sff > 0, sfa / sff, 0.0)
        coh = np.where(sff * saa > 0, np.abs(sfa) ** 2 / (sff * saa), 0.0)
    hits = f.shape[0]
    coh_c = np.clip(coh, 1e-6, 1.0)
    if hits > 1:
        var = np.abs(H) ** 2 * (1.0 - coh_c) / (2.0 * hits * coh_c)
    else:
        # one hit: no coherence; the variance from the noise floor of the response at high frequency
        var = np.full(H.shape, np.median(np.abs(A[0, -max(4, m // 20):]) ** 2) / np.maximum(sff, 1e-30))
    return FRF(freq, H, coh, var, hits, int(pad_factor))


def acceleration_spectrum(acceleration, sample_rate_Hz: float, pad_factor: int = 1):
    """The peak amplitude spectrum of an acceleration record (paper Fig. 8), averaged in power over hits.

    Parameters
    ----------
    acceleration : array_like
        One hit or hits x samples [m/s^2].
    sample_rate_Hz : float
        The sample rate.
    pad_factor : int
        Zero-padding factor.

    Returns
    -------
    f, amplitude : ndarray
        Frequencies [Hz] and peak amplitudes [m/s^2].
    """
    a = _hits(acceleration, "acceleration", "acceleration_spectrum")
    spectra = [amplitude_spectrum(row, sample_rate_Hz, pad_factor=pad_factor) for row in a]
    f = spectra[0][0]
    return f, np.sqrt(np.mean([s[1] ** 2 for s in spectra], axis=0))


def correct_sensor(frf: FRF, sensor) -> FRF:
    """The FRF divided by a sensor's transfer function, where it is not zero; the DC bin is set to 0.

    Parameters
    ----------
    frf : FRF
        The measured FRF.
    sensor : control.LTI
        The sensor's transfer function (a system of s).

    Returns
    -------
    FRF
    """
    f = frf.frequency_Hz
    g = np.ones(f.size, dtype=complex)
    nz = f > 0
    g[nz] = np.asarray(ct.frequency_response(sensor, _TAU * f[nz]).complex).ravel()
    g[~nz] = np.inf
    H = frf.H / g
    return FRF(f, H, frf.coherence, frf.variance / np.abs(g) ** 2, frf.n_hits, frf.pad_factor)


def _band(frf: FRF, band_Hz, caller):
    lo, hi = band_Hz
    idx = np.flatnonzero((frf.frequency_Hz >= lo) & (frf.frequency_Hz <= hi))
    if idx.size < 5 * frf.pad_factor:
        raise HammerError(f"{caller}: the band {lo:g}-{hi:g} Hz holds {idx.size // frf.pad_factor} independent "
                          f"frequency bins of {frf.resolution_Hz:.3g} Hz; at least 5 are needed (a longer record)")
    return idx


def _refine(mag, i, df, f0):
    """Parabola through the log-magnitudes at i-1, i, i+1: (frequency, magnitude)."""
    y0, y1, y2 = np.log(mag[i - 1]), np.log(mag[i]), np.log(mag[i + 1])
    den = y0 - 2 * y1 + y2
    d = 0.5 * (y0 - y2) / den if den < 0 else 0.0
    d = float(np.clip(d, -0.5, 0.5))
    return f0 + d * df, float(np.exp(y1 - 0.25 * (y0 - y2) * d))


def _peak_index(mag, idx):
    return int(idx[np.argmax(mag[idx])])


def _draws(frf: FRF, n: int, seed: int):
    """H1 with its noise drawn anew: independent on the record's own bins, interpolated between
    them on a padded grid (padded bins are not independent)."""
    rng = np.random.default_rng(seed)
    sd = np.sqrt(frf.variance / 2.0)
    own = np.arange(0, frf.H.size, frf.pad_factor)
    noise = rng.standard_normal((n, own.size)) + 1j * rng.standard_normal((n, own.size))
    if frf.pad_factor > 1:
        grid = np.arange(frf.H.size)
        noise = np.array([np.interp(grid, own, z.real) + 1j * np.interp(grid, own, z.imag) for z in noise])
    return frf.H + sd * noise


def prevalent_frequency(frf: FRF, band_Hz=(5.0, 200.0), min_coherence: float = 0.8,
                        n_bootstrap: int = 200, seed: int = 0) -> Peak:
    """The largest resolved peak of |H| in ``band_Hz``, refined, with a bootstrap standard deviation.

    Parameters
    ----------
    frf : FRF
        The accelerance.
    band_Hz : (float, float)
        The band searched.
    min_coherence : float
        The least coherence at the peak.
    n_bootstrap : int
        Bootstrap draws of H1.
    seed : int
        The bootstrap's seed.

    Returns
    -------
    Peak
    """
    caller = "prevalent_frequency"
    idx = _band(frf, band_Hz, caller)
    mag = frf.magnitude
    i = _peak_index(mag, idx)
    f = frf.frequency_Hz
    if i in (idx[0], idx[-1]):
        raise HammerError(f"{caller}: |H| is largest at the edge of the band ({f[i]:.4g} Hz): no peak inside "
                          f"{band_Hz[0]:g}-{band_Hz[1]:g} Hz is resolved")
    if frf.coherence[i] < min_coherence and frf.n_hits > 1:
        raise HammerError(f"{caller}: the coherence at the peak ({f[i]:.4g} Hz) is {frf.coherence[i]:.2f}, below "
                          f"{min_coherence:g}: the hits do not agree there (noise, or the axis is not linear)")
    if mag[i] < 1.5 * np.median(mag[idx]):
        raise HammerError(f"{caller}: the largest |H| in the band ({f[i]:.4g} Hz) is only "
                          f"{mag[i] / np.median(mag[idx]):.2f} times its median: no resonance stands out")
    half = mag[i] / math.sqrt(2.0)
    lo = i
    while lo > idx[0] and mag[lo] > half:
        lo -= 1
    hi = i
    while hi < idx[-1] and mag[hi] > half:
        hi += 1
    width = f[hi] - f[lo]
    if width < 3 * frf.resolution_Hz:
        raise HammerError(f"{caller}: the peak at {f[i]:.4g} Hz is {width:.3g} Hz wide at half power, less than three "
                          f"resolution bins of {frf.resolution_Hz:.3g} Hz: it is not resolved (a longer record)")
    df = frf.bin_Hz
    f_hat, m_hat = _refine(mag, i, df, f[i])
    boot = []
    for H in _draws(frf, n_bootstrap, seed):
        m = np.abs(H)
        j = _peak_index(m, idx[1:-1])
        boot.append(_refine(m, j, df, f[j])[0])
    return Peak(float(f_hat), float(np.std(boot)), float(m_hat), i, float(frf.coherence[i]))


def antiresonance(frf: FRF, peak: Peak, below_Hz: float | None = None) -> float:
    """The deepest minimum of |H| below the peak, refined like the peak.

    Parameters
    ----------
    frf : FRF
        The accelerance.
    peak : Peak
        The resonance.
    below_Hz : float, optional
        The lower end of the search (default half the peak's frequency).

    Returns
    -------
    float
        The anti-resonance [Hz].
    """
    f = frf.frequency_Hz
    lo = 0.5 * peak.frequency_Hz if below_Hz is None else below_Hz
    idx = np.flatnonzero((f >= lo) & (f < f[peak.index]))
    if idx.size < 3:
        raise HammerError("antiresonance: too few bins below the peak")
    mag = frf.magnitude
    j = int(idx[np.argmin(mag[idx])])
    if j in (idx[0], idx[-1]):
        raise HammerError(f"antiresonance: |H| falls toward the edge of {lo:.3g}-{f[peak.index]:.3g} Hz: "
                          "no anti-resonance is resolved below the peak")
    f_hat, _ = _refine(1.0 / mag[j - 1:j + 2], 1, frf.bin_Hz, f[j])
    return float(f_hat)


def _half_power(mag, f, i, lo_idx, hi_idx):
    """Crossings of |H|_max / sqrt 2 by linear interpolation on both sides of the refined peak."""
    f0, m0 = _refine(mag, i, f[1] - f[0], f[i])
    half = m0 / math.sqrt(2.0)
    j = i
    while j > lo_idx and mag[j] > half:
        j -= 1
    f1 = f[j] + (half - mag[j]) / (mag[j + 1] - mag[j]) * (f[j + 1] - f[j])
    k = i
    while k < hi_idx and mag[k] > half:
        k += 1
    f2 = f[k - 1] + (half - mag[k - 1]) / (mag[k] - mag[k - 1]) * (f[k] - f[k - 1])
    return f0, f1, f2


def half_power_damping(frf: FRF, peak: Peak, n_bootstrap: int = 200, seed: int = 1) -> Damping:
    """zeta = (f_2 - f_1) / (2 f_0) from the half-power crossings around ``peak``.

    Parameters
    ----------
    frf : FRF
        The accelerance.
    peak : Peak
        The resonance.
    n_bootstrap : int
        Bootstrap draws of H1.
    seed : int
        The bootstrap's seed.

    Returns
    -------
    Damping
    """
    f = frf.frequency_Hz
    mag = frf.magnitude
    lo_idx = max(1, peak.index - int(round(0.5 * peak.frequency_Hz / frf.bin_Hz)))
    hi_idx = min(f.size - 2, peak.index + int(round(0.5 * peak.frequency_Hz / frf.bin_Hz)))
    f0, f1, f2 = _half_power(mag, f, peak.index, lo_idx, hi_idx)
    boot = []
    for H in _draws(frf, n_bootstrap, seed):
        m = np.abs(H)
        j = peak.index + int(np.argmax(m[peak.index - 1:peak.index + 2])) - 1
        b0, b1, b2 = _half_power(m, f, j, lo_idx, hi_idx)
        boot.append((b2 - b1) / (2 * b0))
    return Damping(float((f2 - f1) / (2 * f0)), float(np.std(boot)), float(f1), float(f2))


def modal_fit(frf: FRF, peak: Peak, band=(0.7, 1.4)) -> ModalFit:
    """Fit one mode with a residual on a band around the peak, weighted by the variance of H1.

    R_0 and A are solved by linear least squares inside the search over (w_0, zeta).

    Parameters
    ----------
    frf : FRF
        The accelerance.
    peak : Peak
        The resonance.
    band : (float, float)
        The band as fractions of the peak's frequency.

    Returns
    -------
    ModalFit
    """
    caller = "modal_fit"
    f = frf.frequency_Hz
    idx = _band(frf, (band[0] * peak.frequency_Hz, band[1] * peak.frequency_Hz), caller)
    idx = idx[idx % frf.pad_factor == 0]     # the record's own (independent) bins only
    s = 1j * _TAU * f[idx]
    H = frf.H[idx]
    w = 1.0 / np.sqrt(np.maximum(frf.variance[idx], 1e-12 * np.max(np.abs(H)) ** 2))

    def solve(z):
        w0, zeta = _TAU * z[0], z[1]
        basis = np.column_stack([np.ones_like(s), s ** 2 / (s ** 2 + 2 * zeta * w0 * s + w0 ** 2)])
        coef, *_ = np.linalg.lstsq(basis * w[:, None], H * w, rcond=None)
        r = (basis @ coef - H) * w
        return np.concatenate([r.real, r.imag]), coef

    z0 = []
    for z_start in (0.01, 0.03, 0.08):
        z0.append(least_squares(lambda z: solve(z)[0], [peak.frequency_Hz, z_start],
                                bounds=([band[0] * peak.frequency_Hz, 1e-4], [band[1] * peak.frequency_Hz, 0.5]),
                                x_scale=[1.0, 0.01], method="trf"))
    res = min(z0, key=lambda r: r.cost)
    resid, coef = solve(res.x)
    dof = max(1, resid.size - 6)
    chi2 = float(resid @ resid / dof)
    jac = res.jac
    try:
        cov = np.linalg.inv(jac.T @ jac) * max(chi2, 1.0)
        sd = np.sqrt(np.diag(cov))
    except np.linalg.LinAlgError:
        sd = np.array([np.nan, np.nan])
    return ModalFit(float(res.x[0]), float(res.x[1]), complex(coef[1]), complex(coef[0]), float(sd[0]),
                    float(sd[1]), (float(f[idx[0]]), float(f[idx[-1]])), chi2)


def belt_stiffness(frequency_Hz: float, J_star_kgm2: float, J_motor_star_kgm2: float,
                   std_Hz: float = 0.0) -> tuple[float, float]:
    """The belt stiffness from the free-free frequency and the inertias.

    omega^2 = k_t (1/J* + 1/J_m*), the belt mode of eq. (8) with the motor torque-free.

    Parameters
    ----------
    frequency_Hz : float
        The free-free mode.
    J_star_kgm2, J_motor_star_kgm2 : float
        The inertias on the screw and on the motor.
    std_Hz : float
        The frequency's standard deviation.

    Returns
    -------
    k, std : float
        k_t [N m/rad] and its standard deviation.
    """
    if not (frequency_Hz > 0 and J_star_kgm2 > 0 and J_motor_star_kgm2 > 0):
        raise HammerError("belt_stiffness: the frequency and both inertias must be positive")
    w = _TAU * frequency_Hz
    k = w ** 2 / (1.0 / J_star_kgm2 + 1.0 / J_motor_star_kgm2)
    return float(k), float(2.0 * k * std_Hz / frequency_Hz)


def inertia_ratio(frequency_Hz: float, antiresonance_Hz: float) -> float:
    """J_m*/J* = (f_0 / f_a)^2 - 1: the free-free mode against the motor side alone on the belt.

    Parameters
    ----------
    frequency_Hz : float
        The free-free mode f_0.
    antiresonance_Hz : float
        The anti-resonance f_a (below f_0).

    Returns
    -------
    float
    """
    if not 0 < antiresonance_Hz < frequency_Hz:
        raise HammerError("inertia_ratio: the anti-resonance must lie below the resonance")
    return float((frequency_Hz / antiresonance_Hz) ** 2 - 1.0)


# --- the model's side: the accelerance of eq. (10) with the motor torque-free ----------------

def model_accelerance(p: AxisParameters, f_Hz, c_Nms: float | None = None) -> np.ndarray:
    """a_top / F of the two-inertia axis, eq. (10), for a force F on the upper base, motor torque-free.

    The force is a torque r F on the screw.

    Parameters
    ----------
    p : AxisParameters
        The axis.
    f_Hz : array_like
        Frequencies.
    c_Nms : float, optional
        Replaces the viscous coefficient (the local slope of the friction where the axis slides).

    Returns
    -------
    ndarray
        The complex accelerance [(m/s^2)/N].
    """
    q = p if c_Nms is None else p.with_(c_Nms=float(c_Nms))
    sys = axis_state_space(q)
    f = np.asarray(f_Hz, dtype=float)
    h = np.ravel(sys[3, 1](2j * np.pi * f))           # theta'' / T_d
    return q.r_m_per_rad ** 2 * h


def linearised_modes(p: AxisParameters, c_Nms: float | None = None) -> dict[str, float]:
    """The belt mode of eq. (10) (motor torque-free) from its eigenvalues.

    Parameters
    ----------
    p : AxisParameters
        The axis.
    c_Nms : float, optional
        Replaces the viscous coefficient.

    Returns
    -------
    dict
        ``frequency_Hz`` and ``zeta``.
    """
    q = p if c_Nms is None else p.with_(c_Nms=float(c_Nms))
    wn, zeta, _ = ct.damp(axis_state_space(q), doprint=False)
    i = int(np.argmax(wn))
    return {"frequency_Hz": float(wn[i] / _TAU), "zeta": float(zeta[i])}


# --- encoder records: the inverse dynamics of a position-controlled axis (Chapter 11) -----------

def five_point_derivative(z, dt: float) -> np.ndarray:
    """dz/dt by the five-point central difference (gain error (w T)^4 / 30), np.gradient at the ends.

    Parameters
    ----------
    z : ndarray
        Samples.
    dt : float
        The sample interval.

    Returns
    -------
    ndarray
    """
    d = np.gradient(z, dt)
    if z.size > 4:
        d[2:-2] = (z[:-4] - 8 * z[1:-3] + 8 * z[3:-1] - z[4:]) / (12 * dt)
    return d


def encoder_band_Hz(x, dt: float, quantum: float, f_max: float, share: float = 1e-3, f_min: float = 10.0,
                    segment: int = 1024) -> float:
    """The band an encoder record resolves: where its quantisation noise in the acceleration stays small.

    The highest frequency up to ``f_max`` at which the counts' noise in the acceleration,
    (2 pi f)^4 q^2 / (6 f_s) a hertz, holds at most ``share`` of the acceleration's power below it.
    Noise in a regressor biases least squares toward zero by about that share (errors in
    variables), so a low-pass for the inverse dynamics ends there.

    Parameters
    ----------
    x : ndarray
        Positions [m].
    dt : float
        The sample interval [s].
    quantum : float
        The encoder's count [m].
    f_max, f_min : float
        The band's bounds [Hz].
    share : float
        The noise's largest share of the power.
    segment : int
        Welch's segment length.

    Returns
    -------
    float
        The band's corner [Hz].
    """
    fs = 1 / dt
    a = five_point_derivative(five_point_derivative(x - x[0], dt), dt)[4:-4]
    f, p = signal.welch(a - a.mean(), fs=fs, nperseg=min(segment, a.size))
    noise = (_TAU * f) ** 4 * quantum ** 2 / (6 * fs)
    df = f[1] - f[0]
    cum_s, cum_n = np.cumsum(np.clip(p - noise, 0, None)) * df, np.cumsum(noise) * df
    ok = (cum_n <= share * cum_s) & (f >= f_min) & (f <= f_max)
    return float(f[ok].max()) if ok.any() else float(f_min)


def fractional_delay(X, lag: float) -> np.ndarray:
    """Columns delayed by ``lag`` samples, X(t - lag T), by a linear phase in the frequency domain.

    Exact for signals band-limited below the Nyquist frequency and, unlike an interpolation
    between samples, without smoothing (which would favour half-sample lags on noisy columns).

    Parameters
    ----------
    X : ndarray
        Samples x columns.
    lag : float
        The delay [samples].

    Returns
    -------
    ndarray
    """
    if lag == 0:
        return X
    n = X.shape[0]
    phase = np.exp(-2j * np.pi * np.fft.rfftfreq(n) * lag)
    return np.fft.irfft(np.fft.rfft(X, axis=0) * phase[:, None], n=n, axis=0)


def reversals(v, rest: float) -> list[int]:
    """Where the speed changes sign beyond +-``rest``.

    Parameters
    ----------
    v : ndarray
        Speeds.
    rest : float
        The speed below which the axis counts as at rest.

    Returns
    -------
    list of int
        The first sample past ``rest`` after each reversal.
    """
    state, turns = 0, []
    for i, vi in enumerate(np.asarray(v, dtype=float).tolist()):
        if vi > rest and state != 1:
            turns += [i] if state == -1 else []
            state = 1
        elif vi < -rest and state != -1:
            turns += [i] if state == 1 else []
            state = -1
    return turns


def near_reversals(x, v, rest: float, distance: float) -> np.ndarray:
    """True within ``distance`` of travel of a reversal, on both sides of it.

    While a compliance between motor and screw winds up against static friction the screw stands
    and the motor moves; both sides, so that the samples kept hold as much acceleration as
    deceleration.  A reversal's position is the extreme of x between the crossings of +-rest
    around it.

    Parameters
    ----------
    x, v : ndarray
        Positions and speeds.
    rest : float
        The speed below which the axis counts as at rest.
    distance : float
        The travel either side.

    Returns
    -------
    ndarray of bool
    """
    out = np.zeros(x.size, dtype=bool)
    turns = reversals(v, rest)
    bounds = [0] + turns + [x.size]
    for j, i in enumerate(turns):
        lo, hi = bounds[j], bounds[j + 2]
        seg = x[lo:hi]
        k = lo + int(np.argmax(seg) if x[i] > x[lo] else np.argmin(seg))
        out[lo:hi] |= np.abs(seg - x[k]) < distance
    return out
