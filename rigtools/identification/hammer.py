"""The hammer test of one axis (paper Section IV.B, Figs. 7-8): FRF, prevalent frequency, belt stiffness, damping.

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
from scipy.optimize import least_squares

from rigtools.figures.style import COLORS, LINESTYLES, PlotHandle
from rigtools.spectra import amplitude_spectrum
from rigtools.physics.axis import axis_state_space
from rigtools.physics.axis import AxisParameters

__all__ = ["HammerError", "FRF", "Peak", "Damping", "ModalFit", "frf_h1", "acceleration_spectrum",
           "correct_sensor", "prevalent_frequency", "antiresonance", "half_power_damping", "modal_fit",
           "belt_stiffness", "inertia_ratio", "model_accelerance", "linearised_modes", "plot_hits",
           "plot_spectrum", "plot_frf", "plot_accelerance"]

TAU = 2.0 * math.pi


class HammerError(ValueError):
    """A hammer-test record that cannot give what was asked; the message says why."""


@dataclass(frozen=True)
class FRF:
    """An accelerance estimate: H [(m/s^2)/N] at ``frequency_Hz`` with its coherence and variance."""

    frequency_Hz: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    variance: np.ndarray
    n_hits: int
    pad_factor: int = 1

    @property
    def magnitude(self) -> np.ndarray:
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
    """The prevalent frequency: the refined peak of |H| with its standard deviation."""

    frequency_Hz: float
    std_Hz: float
    magnitude: float
    index: int
    coherence: float


@dataclass(frozen=True)
class Damping:
    """A modal damping ratio by half power: the crossings f_1 < f_0 < f_2 of |H|_max / sqrt 2."""

    zeta: float
    std: float
    f1_Hz: float
    f2_Hz: float


@dataclass(frozen=True)
class ModalFit:
    """One mode with a residual, H = R_0 + A s^2 / (s^2 + 2 zeta w_0 s + w_0^2), fitted on a band."""

    frequency_Hz: float
    zeta: float
    residue: complex            # A
    residual: complex           # R_0
    std_frequency_Hz: float
    std_zeta: float
    band_Hz: tuple
    chi2_per_dof: float

    def __call__(self, f_Hz) -> np.ndarray:
        s = 1j * TAU * np.asarray(f_Hz, dtype=float)
        w0 = TAU * self.frequency_Hz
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
    """(f [Hz], peak amplitude [m/s^2]) of an acceleration record (paper Fig. 8), averaged in
    power over hits."""
    a = _hits(acceleration, "acceleration", "acceleration_spectrum")
    spectra = [amplitude_spectrum(row, sample_rate_Hz, pad_factor=pad_factor) for row in a]
    f = spectra[0][0]
    return f, np.sqrt(np.mean([s[1] ** 2 for s in spectra], axis=0))


def correct_sensor(frf: FRF, sensor) -> FRF:
    """The FRF divided by a sensor's transfer function (a python-control system of s), where it
    is not zero; at DC the bin is left out (set to 0)."""
    f = frf.frequency_Hz
    g = np.ones(f.size, dtype=complex)
    nz = f > 0
    g[nz] = np.asarray(ct.frequency_response(sensor, TAU * f[nz]).complex).ravel()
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
    """The largest resolved peak of |H| in ``band_Hz``, refined, with a bootstrap standard deviation."""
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
    """The frequency [Hz] of the deepest minimum of |H| between ``below_Hz`` (default 0.5 f_0) and
    the peak, refined like the peak."""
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
    """zeta = (f_2 - f_1) / (2 f_0) from the half-power crossings around ``peak``."""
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
    """Fit one mode with a residual on ``band`` (fractions of the peak frequency), weighted by the
    variance of H1; R_0 and A are solved by linear least squares inside the search over (w_0, zeta)."""
    caller = "modal_fit"
    f = frf.frequency_Hz
    idx = _band(frf, (band[0] * peak.frequency_Hz, band[1] * peak.frequency_Hz), caller)
    idx = idx[idx % frf.pad_factor == 0]     # the record's own (independent) bins only
    s = 1j * TAU * f[idx]
    H = frf.H[idx]
    w = 1.0 / np.sqrt(np.maximum(frf.variance[idx], 1e-12 * np.max(np.abs(H)) ** 2))

    def solve(z):
        w0, zeta = TAU * z[0], z[1]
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
    """(k_t [N m/rad], its standard deviation) from the free-free frequency and the inertias:
    omega^2 = k_t (1/J* + 1/J_m*), the belt mode of eq. (8) with the motor torque-free."""
    if not (frequency_Hz > 0 and J_star_kgm2 > 0 and J_motor_star_kgm2 > 0):
        raise HammerError("belt_stiffness: the frequency and both inertias must be positive")
    w = TAU * frequency_Hz
    k = w ** 2 / (1.0 / J_star_kgm2 + 1.0 / J_motor_star_kgm2)
    return float(k), float(2.0 * k * std_Hz / frequency_Hz)


def inertia_ratio(frequency_Hz: float, antiresonance_Hz: float) -> float:
    """J_m*/J* = (f_0 / f_a)^2 - 1: the free-free mode against the motor side alone on the belt."""
    if not 0 < antiresonance_Hz < frequency_Hz:
        raise HammerError("inertia_ratio: the anti-resonance must lie below the resonance")
    return float((frequency_Hz / antiresonance_Hz) ** 2 - 1.0)


# --- the model's side: the accelerance of eq. (10) with the motor torque-free ----------------

def model_accelerance(p: AxisParameters, f_Hz, c_Nms: float | None = None) -> np.ndarray:
    """a_top / F [(m/s^2)/N] of the two-inertia axis, eq. (10), for a force F on the upper base
    (a torque r F on the screw) with the motor torque-free; ``c_Nms`` replaces the viscous
    coefficient (the local slope of the friction where the axis slides)."""
    q = p if c_Nms is None else p.with_(c_Nms=float(c_Nms))
    sys = axis_state_space(q)
    f = np.asarray(f_Hz, dtype=float)
    h = np.ravel(sys[3, 1](2j * np.pi * f))           # theta'' / T_d
    return q.r_m_per_rad ** 2 * h


def linearised_modes(p: AxisParameters, c_Nms: float | None = None) -> dict[str, float]:
    """The belt mode of eq. (10) (motor torque-free) from its eigenvalues: natural frequency [Hz]
    and damping ratio, with the viscous coefficient ``c_Nms`` if given."""
    q = p if c_Nms is None else p.with_(c_Nms=float(c_Nms))
    wn, zeta, _ = ct.damp(axis_state_space(q), doprint=False)
    i = int(np.argmax(wn))
    return {"frequency_Hz": float(wn[i] / TAU), "zeta": float(zeta[i])}


# --- figures ------------------------------------------------------------------------------

def plot_hits(time, force, acceleration, axes=None, window_s=(0.0, 0.4), hit: int | None = None) -> PlotHandle:
    """The hammer's force and the upper base's acceleration against time (paper Fig. 7): every hit
    in grey, ``hit`` (default the first) in black.  Returns a handle with lines (force, acceleration)
    of the hit drawn in black."""
    f = _hits(force, "force", "plot_hits")
    a = _hits(acceleration, "acceleration", "plot_hits")
    t = np.asarray(time, dtype=float)
    if axes is None:
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 4.8), sharex=True)
    ax_f, ax_a = axes
    k = 0 if hit is None else int(hit)
    for row_f, row_a in zip(f, a):
        ax_f.plot(1e3 * t, row_f, color="#b0b0b0", lw=0.8)
        ax_a.plot(1e3 * t, row_a, color="#b0b0b0", lw=0.8)
    (lf,) = ax_f.plot(1e3 * t, f[k], color=COLORS["measured"], lw=1.2)
    (la,) = ax_a.plot(1e3 * t, a[k], color=COLORS["measured"], lw=1.0)
    ax_f.set_ylabel("hammer force [N]")
    ax_a.set_ylabel("acceleration [m/s$^2$]")
    ax_a.set_xlabel("time [ms]")
    ax_a.set_xlim(1e3 * window_s[0], 1e3 * window_s[1])
    return PlotHandle(ax_f.figure, (ax_f, ax_a), (lf, la))


def plot_spectrum(f_Hz, amplitude, ax=None, f_max: float = 150.0, mark_Hz: float | None = None) -> PlotHandle:
    """The acceleration's peak amplitude spectrum (paper Fig. 8), with the prevalent frequency marked."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    f = np.asarray(f_Hz, dtype=float)
    keep = f <= f_max
    (line,) = ax.plot(f[keep], np.asarray(amplitude)[keep], color=COLORS["measured"], lw=1.2)
    texts = []
    if mark_Hz is not None:
        ax.axvline(mark_Hz, color=COLORS["reference"], ls=":", lw=1.2)
        texts.append(ax.annotate(f"{mark_Hz:.1f} Hz", xy=(mark_Hz, ax.get_ylim()[1] * 0.9), xytext=(6, 0),
                                 textcoords="offset points", color=COLORS["reference"]))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [m/s$^2$]")
    ax.set_xlim(0, f_max)
    return PlotHandle(ax.figure, (ax,), (line,), tuple(texts))


def plot_frf(frf: FRF, axes=None, models: dict | None = None, band_Hz=(20.0, 90.0), raw: FRF | None = None,
             fit: ModalFit | None = None) -> PlotHandle:
    """|H1| with the coherence below it on ``band_Hz``; ``models`` {label: (f, H)} drawn in the house
    colours, ``raw`` the FRF before the sensor's correction, ``fit`` the modal fit on its band."""
    import matplotlib.pyplot as plt
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.0), sharex=True, height_ratios=(3, 1))
    ax_h, ax_c = axes
    f = frf.frequency_Hz
    keep = (f >= band_Hz[0]) & (f <= band_Hz[1])
    lines = []
    if raw is not None:
        (l0,) = ax_h.plot(f[keep], np.abs(raw.H[keep]), color="#a0a0a0", lw=1.0, label="measured, uncorrected")
        lines.append(l0)
    (l1,) = ax_h.plot(f[keep], np.abs(frf.H[keep]), color=COLORS["measured"], lw=1.4, label="measured H1")
    lines.append(l1)
    for label, (fm, hm) in (models or {}).items():
        key = label.split()[0].lower()
        (lm,) = ax_h.plot(fm, np.abs(hm), color=COLORS.get(key, COLORS["nominal"]),
                          ls=LINESTYLES.get(key, "-"), lw=1.4, label=label)
        lines.append(lm)
    if fit is not None:
        ff = np.linspace(*fit.band_Hz, 400)
        (lf,) = ax_h.plot(ff, np.abs(fit(ff)), color=COLORS["extended"], ls="--", lw=1.4, label="modal fit")
        lines.append(lf)
    ax_h.set_yscale("log")
    ax_h.set_ylabel("|a / F| [(m/s$^2$)/N]")
    ax_h.legend()
    (lc,) = ax_c.plot(f[keep], frf.coherence[keep], color=COLORS["measured"], lw=1.2)
    lines.append(lc)
    ax_c.set_ylim(0.0, 1.05)
    ax_c.set_ylabel("coherence [-]")
    ax_c.set_xlabel("frequency [Hz]")
    ax_c.set_xlim(*band_Hz)
    return PlotHandle(ax_h.figure, (ax_h, ax_c), tuple(lines))


def plot_accelerance(p: AxisParameters, belt_Hz: float = 48.0, belt_damping: float = 0.02, measured: FRF | None = None,
                     c_Nms: float | None = None, ax=None, band_Hz=(20.0, 90.0)) -> PlotHandle:
    """The model's accelerance with the belt at ``belt_Hz`` and ``belt_damping`` (the inertias fixed),
    against a measured FRF: the static figure and the widget of the chapter."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    q = p.with_(belt_frequency_Hz=float(belt_Hz), belt_damping=float(belt_damping))
    f = np.linspace(band_Hz[0], band_Hz[1], 800)
    lines = []
    if measured is not None:
        keep = (measured.frequency_Hz >= band_Hz[0]) & (measured.frequency_Hz <= band_Hz[1])
        (lm,) = ax.plot(measured.frequency_Hz[keep], np.abs(measured.H[keep]), color=COLORS["measured"], lw=1.4,
                        label="measured H1")
        lines.append(lm)
    (ln,) = ax.plot(f, np.abs(model_accelerance(q, f, c_Nms)), color=COLORS["nominal"], lw=1.4,
                    label=f"model: belt {belt_Hz:.1f} Hz, zeta {belt_damping:.3f}")
    lines.append(ln)
    ax.set_yscale("log")
    ax.set_ylim(0.01, 1.0)
    ax.set_xlim(*band_Hz)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|a / F| [(m/s$^2$)/N]")
    ax.legend(loc="upper left")
    return PlotHandle(ax.figure, (ax,), tuple(lines))
