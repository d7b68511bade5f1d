"""Virtual mount: the gimbal on its springs and roll damper, shaken and measured in time.

A stepped-sine experiment as the rig would run it: for every set frequency and
base level the shaker moves the base with the waveform of the thesis's linkage
(its overtones included), the payload's motion is integrated in time, and two
accelerometers (CXL04LP3: DC-100 Hz, noise, +-4 g, 16 bits at 1 kHz), one under
and one above the mount, are sampled for a run after the motion has settled.  The
rig software estimates the shaker frequency from the base channel
(:func:`rigtools.spectra.estimate_tone`) and the amplitude at the fundamental in
both channels (:func:`rigtools.spectra.fit_harmonics`), and logs one row
``f [Hz], base [m/s^2], top [m/s^2]``.

The physics is that of :mod:`rigtools.physics.mount`, beyond the book's first-harmonic
models:

* the roll damper's friction is the smooth law ``mu tanh(z' / v_s)``
  (:func:`rigtools.physics.mount.smooth_friction`), not the sign function whose
  describing function the model uses; it sticks, creeps and slips as the ODE decides;
* the springs may stiffen, ``k3 z^3``, integrated exactly, not by harmonic balance;
* a second mode (a mass ``rho m`` on a spring and damper on the top plate) may be
  present;
* the base motion has the linkage's harmonics, and the shaker's level differs
  from the set level by a few per cent.

Per unit payload mass ``m`` (the total on the springs), with ``z = x1 - y`` and
``w = x2 - x1``::

    F(z, z')  = w_n^2 z + 2 zeta w_n z' + k3 z^3 + mu tanh(z' / v_s)
    F2(w, w') = w2^2 w + 2 zeta2 w2 w'
    x1'' = (-F + rho F2) / (1 - rho),   z'' = x1'' - y'',   w'' = -F2 - x1''

All runs of an experiment are integrated together, one vectorised state, by the
classical fourth-order Runge-Kutta method at a fixed step of a fraction of the
DAQ period, so that the accelerometers are sampled on the integration grid.  Each
run starts from the first-harmonic steady state of the book's model (the upper
branch of a stiffening spring: a slow upward sweep arrives on it); what the ODE
does differently settles during ``settle_s`` before the run is recorded.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize_scalar

from rigtools.physics.linkage import ShakerGeometry, frame_position_mounted
from rigtools.rigs.shaker import TABLE_6_1
from rigtools.physics.mount import dynamic_mass_ratio, harmonic_balance, restoring_acceleration, second_mode_acceleration
from rigtools.records import Record, make_record
from rigtools.rigs.mount import BOOK_LEVELS_M_PER_S2, BOOK_MOUNT, book_frequencies
from rigtools.spectra import estimate_tone, fit_harmonics
from rigtools.virtual_rig.shaker import Accelerometer

__all__ = ["VirtualMount", "ROLL_DAMPER_RIG", "DASHPOT_RIG", "STIFFENING_RIG", "SECOND_MODE_RIG"]


@dataclass(frozen=True)
class VirtualMount:
    """The mount as simulated hardware.

    Parameters
    ----------
    fn_Hz, zeta : float
        The payload on the springs and the viscous part of the damping.
    mu_m_per_s2 : float
        The roll damper's friction force per payload mass (0: no roll damper).
    friction_velocity_m_per_s : float
        ``v_s`` of the smooth friction law.
    k3_per_m2s2 : float
        Cubic stiffening of the springs per payload mass.
    second_mode : tuple or None
        ``(f2_Hz, mass_ratio, zeta2)`` of a second mass on the top plate.
    base_accelerometer, top_accelerometer : Accelerometer
        The two channels.
    linkage : ShakerGeometry
        The shaker's linkage.
    linkage_x_mm : float
        Carriage position whose frame waveform (harmonics) the base follows.
    n_base_harmonics : int
        Harmonics of the base motion simulated.
    level_scatter : float
        Rms relative departure of the shaker's level from the set level.
    daq_rate_hz, steps_per_sample, settle_s, run_s : float
        Sampling and timing of each run.
    seed : int
        Seed of the rig's random generator.
    """

    fn_Hz: float = 8.0
    zeta: float = 0.05
    mu_m_per_s2: float = 0.0
    friction_velocity_m_per_s: float = 0.0005
    k3_per_m2s2: float = 0.0
    second_mode: tuple | None = None
    base_accelerometer: Accelerometer = field(default_factory=Accelerometer)
    top_accelerometer: Accelerometer = field(default_factory=Accelerometer)
    linkage: ShakerGeometry = field(default_factory=lambda: TABLE_6_1)
    linkage_x_mm: float = 50.0
    n_base_harmonics: int = 3
    level_scatter: float = 0.03
    daq_rate_hz: float = 1000.0
    steps_per_sample: int = 2
    settle_s: float = 1.5
    run_s: float = 1.0
    seed: int = 11

    def __post_init__(self):
        if not (self.fn_Hz > 0 and self.zeta >= 0 and self.mu_m_per_s2 >= 0 and self.k3_per_m2s2 >= 0):
            raise ValueError("VirtualMount: fn_Hz must be positive; zeta, mu and k3 non-negative")
        if self.friction_velocity_m_per_s <= 0:
            raise ValueError("VirtualMount: friction_velocity_m_per_s must be positive")
        if self.second_mode is not None:
            f2, rho, z2 = self.second_mode
            if not (f2 > 0 and 0 < rho < 1 and z2 >= 0):
                raise ValueError("VirtualMount: second_mode must be (f2_Hz > 0, 0 < mass_ratio < 1, zeta2 >= 0)")

    def with_(self, **changes) -> "VirtualMount":
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Field names and their new values.

        Returns
        -------
        VirtualMount
        """
        return replace(self, **changes)

    def _steps_per_sample(self) -> int:
        """Integration steps per DAQ sample: at least ``steps_per_sample``, more where the
        friction law's slope mu / v_s would make the explicit step unstable."""
        stiff = self.mu_m_per_s2 / self.friction_velocity_m_per_s
        return max(int(self.steps_per_sample), int(np.ceil(stiff / (1.5 * self.daq_rate_hz))))

    # -- the shaker's base motion ------------------------------------------------------
    def _base_harmonics(self):
        """Complex harmonics k = 1..K of the linkage's frame motion, normalised to c_1 = 1."""
        theta = np.linspace(0.0, 2 * np.pi, 128, endpoint=False)
        y = frame_position_mounted(self.linkage_x_mm, theta, self.linkage)
        c = 2.0 * np.fft.rfft(y)[1:self.n_base_harmonics + 1] / theta.size
        return c / c[0]

    # -- the simulation ------------------------------------------------------------------
    def _accelerations(self, f_Hz, level, rng):
        """True base and top accelerations of every run, sampled at the integration rate.

        Returns ``(rate_hz, base, top, n_lead)`` with arrays of shape (runs, samples) covering
        the last 0.1 s of the settling (``n_lead`` samples, a lead-in for the sensor filters)
        and the run.
        """
        w = 2 * np.pi * np.asarray(f_Hz, float)
        lev = np.asarray(level, float)
        n_runs = w.size
        dt = 1.0 / (self.daq_rate_hz * self._steps_per_sample())
        k = np.arange(1, self.n_base_harmonics + 1)
        phase0 = rng.uniform(0, 2 * np.pi, n_runs)
        # base acceleration sum_k Re(C_k exp(j k w t)); C_1 = level exp(j phase0)
        shape = self._base_harmonics()
        coef = (lev[:, None] * shape[None, :] * k[None, :] ** 2 * np.exp(1j * k[None, :] * phase0[:, None]))

        def base_acc(t):
            return np.real(np.sum(coef * np.exp(1j * k[None, :] * (w[:, None] * t)), axis=1))

        wn = 2 * np.pi * self.fn_Hz
        mu, vs, k3, zeta = self.mu_m_per_s2, self.friction_velocity_m_per_s, self.k3_per_m2s2, self.zeta
        fn = self.fn_Hz
        if self.second_mode is not None:
            f2, rho, zeta2 = self.second_mode
            w2 = 2 * np.pi * f2
        else:
            rho, w2, zeta2 = 0.0, 1.0, 0.0

        def top_acc(s):
            force = restoring_acceleration(s[0], s[1], fn, zeta, k3, mu, vs)
            if rho:
                f2force = second_mode_acceleration(s[2], s[3], f2, zeta2)
                return (-force + rho * f2force) / (1 - rho), f2force
            return -force, None

        def deriv(s, t):
            x1dd, f2force = top_acc(s)
            out = [s[1], x1dd - base_acc(t)]
            if rho:
                out += [s[3], -f2force - x1dd]
            return np.array(out)

        # start on the first-harmonic steady state of the book's model
        hb = harmonic_balance(w / (2 * np.pi), lev, self.fn_Hz, zeta, mu_m_per_s2=mu, k3_per_m2s2=k3,
                              second_mode=self.second_mode)
        zamp = hb.relative_m
        with np.errstate(divide="ignore", invalid="ignore"):
            c_eq = 2 * zeta * wn + np.where(zamp > 0, 4 * mu / (np.pi * w * zamp), 0.0)
        kappa = wn * wn + 0.75 * k3 * zamp**2
        d = (np.ones(n_runs, complex) if self.second_mode is None
             else dynamic_mass_ratio(w / (2 * np.pi), *self.second_mode))
        ab = coef[:, 0]
        zp = np.where(hb.stuck, 0.0, -d * ab / (kappa + 1j * w * c_eq - w * w * d))
        # the overtones of the base start on the steady state of the viscous, linearised mount
        zk = [zp]
        for i in range(1, k.size):
            wk = k[i] * w
            dk = (np.ones(n_runs, complex) if self.second_mode is None
                  else dynamic_mass_ratio(wk / (2 * np.pi), *self.second_mode))
            zk.append(np.where(hb.stuck, 0.0, -dk * coef[:, i] / (kappa + 2j * zeta * wn * wk - wk * wk * dk)))
        z0 = sum(zk)
        v0 = sum(1j * k[i] * w * zk[i] for i in range(k.size))
        state = [z0.real, v0.real]
        if rho:
            wsum, usum = 0.0, 0.0
            for i in range(k.size):
                wk = k[i] * w
                x1 = -coef[:, i] / (wk * wk) + zk[i]
                h2 = (w2 * w2 + 2j * zeta2 * w2 * wk) / (w2 * w2 - wk * wk + 2j * zeta2 * w2 * wk)
                wsum = wsum + (h2 - 1.0) * x1
                usum = usum + 1j * wk * (h2 - 1.0) * x1
            state += [np.real(wsum), np.real(usum)]
        s = np.array(state)

        n_settle = int(round(self.settle_s / dt))
        n_lead = int(round(0.1 / dt))
        n_run = int(round(self.run_s / dt))
        n_total = n_settle + n_run
        out_base = np.empty((n_runs, n_lead + n_run))
        out_top = np.empty((n_runs, n_lead + n_run))
        j = 0
        for i in range(n_total):
            t = i * dt
            if i >= n_settle - n_lead:
                out_base[:, j] = base_acc(t)
                out_top[:, j] = top_acc(s)[0]
                j += 1
            k1 = deriv(s, t)
            k2 = deriv(s + 0.5 * dt * k1, t + 0.5 * dt)
            k3_ = deriv(s + 0.5 * dt * k2, t + 0.5 * dt)
            k4 = deriv(s + dt * k3_, t + dt)
            s = s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3_ + k4)
        return 1.0 / dt, out_base, out_top, n_lead

    def runs(self, f_Hz, level_m_per_s2, rng=None):
        """Sampled accelerometer signals of the runs at set frequencies and base levels.

        Parameters
        ----------
        f_Hz, level_m_per_s2 : array_like
            Set frequencies, Hz, and base levels, m/s^2 (broadcast).
        rng : numpy.random.Generator, optional
            The rig's generator (default: seeded by ``seed``).

        Returns
        -------
        daq_rate_hz : float
        base, top : ndarray
            Accelerometer readings, m/s^2, shape (runs, samples) at the DAQ rate.
        """
        f, lev = np.broadcast_arrays(np.asarray(f_Hz, float), np.asarray(level_m_per_s2, float))
        f, lev = f.ravel(), lev.ravel()
        if np.any(f <= 0) or np.any(lev <= 0):
            raise ValueError("VirtualMount.runs: frequencies and levels must be positive")
        if np.any(f >= self.daq_rate_hz / 4):
            raise ValueError(f"VirtualMount.runs: frequencies must lie below {self.daq_rate_hz / 4:g} Hz")
        rng = np.random.default_rng(self.seed) if rng is None else rng
        actual = lev * (1.0 + self.level_scatter * rng.standard_normal(lev.size))
        rate, base, top, lead = self._accelerations(f, actual, rng)
        ratio = self._steps_per_sample()
        base_m = np.array([self.base_accelerometer.measure(b, rate, rng)[lead::ratio] for b in base])
        top_m = np.array([self.top_accelerometer.measure(x, rate, rng)[lead::ratio] for x in top])
        return self.daq_rate_hz, base_m, top_m

    @staticmethod
    def _fundamental(signal, fs, f_set):
        """Shaker frequency from the base channel: the tone estimate, refined by least squares on
        the fundamental and its overtones together (one tone alone is biased by the overtones)."""
        tone = estimate_tone(signal, fs, fmin_hz=0.8 * f_set, fmax_hz=1.2 * f_set)
        half = 0.5 * fs / signal.size
        res = minimize_scalar(lambda f: fit_harmonics(signal, fs, f, n_harmonics=3).residual_rms,
                              bounds=(tone.frequency_hz - half, tone.frequency_hz + half), method="bounded",
                              options={"xatol": 1e-7})
        return float(res.x)

    def amplitude_noise_m_per_s2(self) -> float:
        """Standard deviation of an amplitude estimate from one run: sigma sqrt(2 / N) of the noisier channel.

        Returns
        -------
        float
            m/s^2.
        """
        n = int(round(self.run_s * self.daq_rate_hz))
        sigma = max(self.base_accelerometer.noise_m_per_s2, self.top_accelerometer.noise_m_per_s2)
        lsb = max(self.base_accelerometer.lsb_m_per_s2, self.top_accelerometer.lsb_m_per_s2)
        return float(np.sqrt((sigma**2 + lsb**2 / 12.0) * 2.0 / n))

    def amplitudes(self, f_Hz, level_m_per_s2, rng=None):
        """What the rig software logs for each run: (frequency Hz, base amplitude, top amplitude).

        Runs in which an accelerometer reached its range are returned too (see ``stepped_sine``).

        Parameters
        ----------
        f_Hz, level_m_per_s2 : array_like
            Set frequencies, Hz, and base levels, m/s^2 (broadcast).
        rng : numpy.random.Generator, optional
            The rig's generator.

        Returns
        -------
        ndarray
            Shape (runs, 3).
        """
        return self._amplitudes(f_Hz, level_m_per_s2, rng)[0]

    def _amplitudes(self, f_Hz, level_m_per_s2, rng=None):
        f_set = np.broadcast_arrays(np.asarray(f_Hz, float), np.asarray(level_m_per_s2, float))[0].ravel()
        fs, base, top = self.runs(f_Hz, level_m_per_s2, rng)
        clipped = ((np.max(np.abs(base), axis=1) >= 0.999 * self.base_accelerometer.range_m_per_s2)
                   | (np.max(np.abs(top), axis=1) >= 0.999 * self.top_accelerometer.range_m_per_s2))
        rows = []
        for f0, b, x in zip(f_set, base, top):
            f_hat = self._fundamental(b, fs, f0)
            hb = fit_harmonics(b, fs, f_hat, n_harmonics=3)
            ht = fit_harmonics(x, fs, f_hat, n_harmonics=3)
            rows.append((f_hat, hb.amplitudes[0], ht.amplitudes[0]))
        return np.array(rows), clipped

    def stepped_sine(self, f_Hz=None, levels_m_per_s2=BOOK_LEVELS_M_PER_S2, title: str | None = None) -> Record:
        """The mount experiment as a ``mount`` record: every frequency at every base level.

        Parameters
        ----------
        f_Hz : array_like, optional
            Set frequencies, Hz (default :func:`rigtools.rigs.mount.book_frequencies`).
        levels_m_per_s2 : sequence of float
            Base levels, m/s^2, each swept upward in turn.
        title : str, optional
            The record's title.

        Returns
        -------
        Record
            A ``mount`` record; runs whose accelerometer reached its range are left out.
        """
        f = book_frequencies() if f_Hz is None else np.asarray(f_Hz, float)
        ff, ll = np.meshgrid(f, np.asarray(levels_m_per_s2, float), indexing="ij")
        order = np.lexsort((ff.ravel(), ll.ravel()))  # level by level, each swept upward
        ff, ll = ff.ravel()[order], ll.ravel()[order]
        rng = np.random.default_rng(self.seed)
        rows, clipped = self._amplitudes(ff, ll, rng)
        # an experimenter keeps both accelerometers in range: clipped runs are left out
        rows = rows[~clipped]
        meta = {
            "title": title or "linear mount, stepped sine at several base levels",
            "source": f"virtual rig (rigtools.virtual_rig.mount.VirtualMount), seed {self.seed}",
            "run": f"{self.settle_s:g} s settling and {self.run_s:g} s at {self.daq_rate_hz:g} Hz per point",
            "levels_m_per_s2": " ".join(f"{v:g}" for v in np.unique(ll)),
            "amplitude_noise_m_per_s2": f"{self.amplitude_noise_m_per_s2():.2g}",
        }
        if np.any(clipped):
            meta["left_out"] = (f"{int(clipped.sum())} run(s) whose accelerometer reached its range "
                                f"(+-{self.top_accelerometer.range_m_per_s2:.3g} m/s^2)")
        return make_record("mount", {"f [Hz]": np.round(rows[:, 0], 4), "base [m/s^2]": np.round(rows[:, 1], 5),
                                     "top [m/s^2]": np.round(rows[:, 2], 5)}, **meta)


#: The gimbal's mount as the book assumes it (:data:`rigtools.rigs.mount.BOOK_MOUNT`): 8 Hz springs,
#: zeta = 0.05 of viscous damping and a roll damper of 0.4 m/s^2 per kg of payload.
ROLL_DAMPER_RIG = VirtualMount(fn_Hz=BOOK_MOUNT.fn_Hz, zeta=BOOK_MOUNT.zeta, mu_m_per_s2=BOOK_MOUNT.mu_m_per_s2,
                               seed=21)
#: The same springs with a dashpot (zeta = 0.12) instead of the roll damper: a linear mount.
DASHPOT_RIG = VirtualMount(fn_Hz=8.0, zeta=0.12, seed=22)
#: A dashpot mount (zeta = 0.08) whose springs stiffen: k3 = 2e7 / (m^2 s^2), 8 % at 4.5 mm.
STIFFENING_RIG = VirtualMount(fn_Hz=8.0, zeta=0.08, k3_per_m2s2=2e7, seed=23)
#: A dashpot mount (zeta = 0.08) with a second mode: 15 % of the payload at 17 Hz, zeta2 = 0.04.
SECOND_MODE_RIG = VirtualMount(fn_Hz=8.0, zeta=0.08, second_mode=(17.0, 0.15, 0.04), seed=24)
