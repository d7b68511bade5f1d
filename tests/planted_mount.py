"""Seeded random ``mount`` records with a planted cause, by two routes.

* ``time``: the virtual mount (:class:`rigtools.virtual_rig.mount.VirtualMount`)
  integrates the payload in time with a smooth friction law ``mu tanh(v / v_s)``
  (which sticks and slips as the ODE decides, not as the describing function
  says), an exact cubic spring or a second mass, drives it with the linkage's
  waveform (overtones included), samples two accelerometers with noise and
  16-bit quantisation, and estimates the amplitudes at the fundamental from
  1 s runs;
* ``table``: the independent route of ``tests/independent_mount.py`` (numpy and
  scipy only): the periodic steady state of its own equations of motion with its
  own smoothed friction law, by ``solve_ivp`` and shooting, level by level swept
  upward, the amplitudes at the fundamental by least squares, with multiplicative
  and additive errors on each channel's amplitude.

The frequency grid (band, number and spacing), the number and size of the base
levels, the mount (fn, zeta), the planted cause and its size, and the noise are
drawn from a seeded generator.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import independent_mount
from rigtools.virtual_rig import Accelerometer
from rigtools.virtual_rig.mount import VirtualMount

CAUSES = ("friction-damping", "stiffening-spring", "second-mode", None)
MAIN = {"friction-damping": "mu_m_per_s2", "stiffening-spring": "k3_per_m2s2", "second-mode": "f2_Hz"}


@dataclass(frozen=True)
class Case:
    seed: int
    cause: str | None
    route: str
    fn_Hz: float
    zeta: float
    levels: tuple
    f_Hz: tuple
    mu_m_per_s2: float = 0.0
    k3_per_m2s2: float = 0.0
    second_mode: tuple | None = None
    noise: float = 0.006       # accelerometer noise, m/s^2 rms (time route)
    relative_noise: float = 0.005  # per channel amplitude (table route)

    @property
    def truth(self) -> float | None:
        if self.cause is None:
            return None
        return {"friction-damping": self.mu_m_per_s2, "stiffening-spring": self.k3_per_m2s2,
                "second-mode": None if self.second_mode is None else self.second_mode[0]}[self.cause]


def _grid(rng, fn, f_top=None):
    f_lo = rng.uniform(2.5, 0.6 * fn)
    f_hi = rng.uniform(2.6, 3.5) * fn if f_top is None else f_top
    n = int(rng.integers(14, 25))
    f = np.geomspace(f_lo, min(f_hi, 45.0), n)
    f = f * (1 + 0.01 * rng.uniform(-1, 1, n))  # an uneven grid
    return tuple(np.round(np.sort(f), 2))


def draw_cases(n: int, master_seed: int):
    """``n`` cases whose causes are a shuffled balanced list; everything else random."""
    rng = np.random.default_rng(master_seed)
    causes = [CAUSES[i % len(CAUSES)] for i in range(n)]
    rng.shuffle(causes)
    cases = []
    count = {c: 0 for c in CAUSES}
    for cause in causes:
        route = ("time", "table")[count[cause] % 2]
        count[cause] += 1
        fn = float(rng.uniform(6.0, 11.0))
        n_levels = int(rng.integers(2, 5))
        a_min = float(rng.uniform(0.3, 1.0))
        levels = tuple(np.round(a_min * np.cumprod([1.0] + list(rng.uniform(1.6, 2.4, n_levels - 1))), 3))
        kw = {}
        if cause == "friction-damping":
            zeta = float(rng.uniform(0.02, 0.08))
            kw["mu_m_per_s2"] = float(rng.uniform(0.2, 0.7) * a_min)
            f = _grid(rng, fn)
        elif cause == "stiffening-spring":
            zeta = float(rng.uniform(0.04, 0.15))
            wn = 2 * np.pi * fn
            z_max = levels[-1] / (2 * zeta * wn**2)     # linear resonance amplitude at the top level
            shift = float(rng.uniform(0.03, 0.10))     # backbone shift there
            kw["k3_per_m2s2"] = float(((1 + shift) ** 2 - 1) * wn**2 / (0.75 * z_max**2))
            f = _grid(rng, fn)
        elif cause == "second-mode":
            zeta = float(rng.uniform(0.03, 0.2))
            f2 = float(rng.uniform(1.5, 2.4) * fn)
            kw["second_mode"] = (f2, float(rng.uniform(0.08, 0.3)), float(rng.uniform(0.02, 0.1)))
            f = _grid(rng, fn, f_top=max(1.3 * f2, rng.uniform(2.6, 3.5) * fn))
        else:
            zeta = float(rng.uniform(0.03, 0.25))
            f = _grid(rng, fn)
        cases.append(Case(int(rng.integers(1 << 30)), cause, route, fn, zeta, levels, f,
                          noise=float(rng.uniform(0.003, 0.02)),
                          relative_noise=float(rng.uniform(0.002, 0.01)), **kw))
    return cases


def make_case_record(case: Case):
    rng = np.random.default_rng(case.seed)
    if case.route == "time":
        sensor = Accelerometer(noise_m_per_s2=case.noise)
        rig = VirtualMount(fn_Hz=case.fn_Hz, zeta=case.zeta, mu_m_per_s2=case.mu_m_per_s2,
                           k3_per_m2s2=case.k3_per_m2s2, second_mode=case.second_mode,
                           base_accelerometer=sensor, top_accelerometer=sensor,
                           linkage_x_mm=float(rng.uniform(20.0, 100.0)), seed=case.seed)
        return rig.stepped_sine(case.f_Hz, case.levels, title="planted case, time-domain route")
    return independent_mount.record(case.seed, case.fn_Hz, case.zeta, case.f_Hz, case.levels,
                                    mu=case.mu_m_per_s2, k3=case.k3_per_m2s2, second_mode=case.second_mode,
                                    relative_noise=case.relative_noise)
