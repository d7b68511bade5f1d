"""The second route of the axis-dynamics hidden-effect tests, with numpy and scipy alone.

A continuous model integrated by ``scipy.integrate.solve_ivp`` (LSODA), its own code: a
current-controlled motor (a first-order current loop) under a continuous cascade controller
(P position loop with speed feedforward, PI speed loop on the true speed of the motor), the
belt as two masses on a spring and damper, the load's own spring and a constant load force, and
a smooth friction law that is not the package's: tanh over 0.5 mm/s for the direction, and a
rational Stribeck hump ``Fs / (1 + u^2 + u^4/2 + u^6/6)``, u = v/vs (not the catalogue's
exponential: it falls like the Gaussian through the hump and far more slowly beyond it); sampled at 1 kHz, the encoder rounded to its own count (1 or 5 um), the current read
with AR(1) noise.  Only the record writer comes from rigtools; the reference (the excitation) is
given as a function of time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from rigtools.records import make_record

TAU = 2 * math.pi


@dataclass(frozen=True)
class Plant:
    """The continuous axis: mass [kg], viscous coefficient [N s/m], Coulomb level, static hump and its
    speed [N, m/s], load force [N], spring [N/m]; with a belt, the screw side's share of the mass and
    the free-free frequency [Hz] (None: rigid)."""

    mass_kg: float
    c_Ns_per_m: float
    Fc_N: float
    Fs_N: float
    vs_m_per_s: float
    load_N: float
    k_N_per_m: float
    screw_ratio: float = 1.0
    free_Hz: float | None = None


def hump(v: float, vs: float) -> float:
    """The Stribeck hump of unit height, ``1 / (1 + u^2 + u^4/2 + u^6/6)`` with u = v / vs: flat at rest,
    0.375 at vs, falling as 6 (vs/v)^6 far beyond it."""
    u2 = (v / vs) ** 2
    return 1.0 / (1.0 + u2 * (1.0 + u2 * (0.5 + u2 / 6.0)))


def ivp_record(plant: Plant, ref, duration_s: float, noise_N: float, rng):
    """An axis-dynamics record of ``plant`` following ``ref(t)`` [m] for ``duration_s``, the drive's and
    the record's randomness drawn from ``rng``."""
    M, c = plant.mass_kg, plant.c_Ns_per_m
    belt = plant.free_Hz is not None
    rho = plant.screw_ratio if belt else 1.0
    m1, m2 = M * (1.0 - rho), M * rho
    if belt:
        w0 = TAU * plant.free_Hz
        kb = w0 ** 2 * m1 * m2 / M
        cb = 2 * float(rng.uniform(0.01, 0.05)) * w0 * m1 * m2 / M
    eps = 5e-4
    Fc, Fs, vs, load = plant.Fc_N, plant.Fs_N, plant.vs_m_per_s, plant.load_N
    k_sp, x_rest = plant.k_N_per_m, float(rng.uniform(-0.002, 0.002))
    # the drive: a current loop of time constant tau_i (current i in A, force K_F i), commanded by a
    # continuous cascade: v_cmd = K_x (r - x) + dr/dt, a PI speed loop on the motor's speed
    K_F, tau_i = 150.0, float(rng.uniform(2e-4, 5e-4))
    i_max = 600.0 / K_F
    wv = TAU * float(rng.uniform(15.0, 30.0))
    Kv = M * wv
    Ki = Kv * wv / 4.0
    K_x = wv / 5.0
    dt = 1e-3
    h = 1e-4

    def friction(v):
        th = math.tanh(v / eps)
        return Fc * th + (Fs * th * hump(v, vs) if Fs else 0.0) + c * v

    # the reference as a smooth curve through its 1 kHz samples (a set point that a controller
    # differentiates must not jump), tabulated at 0.1 ms
    t1 = np.arange(int(round((duration_s + 0.1) / dt))) * dt
    spline = CubicSpline(t1, np.asarray(ref(t1), dtype=float))
    tg = np.arange(int(round((duration_s + 0.05) / h))) * h
    rg, drg = spline(tg), spline(tg, 1)

    def rhs(t, y):
        k = min(int(t / h), tg.size - 2)
        w = t / h - k
        r = rg[k] + w * (rg[k + 1] - rg[k])
        dr = drg[k] + w * (drg[k + 1] - drg[k])
        if belt:
            x1, v1, x2, v2, i, z = y
            fb = kb * (x1 - x2) + cb * (v1 - v2)
            a1 = (K_F * i - fb) / m1
            a2 = (fb - friction(v2) - k_sp * (x2 - x_rest) - load) / m2
            x, v = x1, v1
        else:
            x, v, i, z = y
            a1 = (K_F * i - friction(v) - k_sp * (x - x_rest) - load) / M
        e_v = K_x * (r - x) + dr - v
        i_cmd = max(min((Kv * e_v + Ki * z) / K_F, i_max), -i_max)
        di = (i_cmd - i) / tau_i
        if belt:
            return [v1, a1, v2, a2, di, e_v]
        return [v, a1, di, e_v]

    y0 = [0.0] * (6 if belt else 4)
    t_eval = np.arange(int(round(duration_s / dt))) * dt
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, method="LSODA", t_eval=t_eval, rtol=1e-5, atol=1e-9,
                    max_step=2e-3)
    if not sol.success:
        raise RuntimeError(f"planted ivp case failed: {sol.message}")
    x = sol.y[0]
    i = sol.y[4] if belt else sol.y[2]
    q = 1e-6 if belt else float(rng.choice([1e-6, 5e-6]))
    pos = np.round(x / q) * q
    noise = np.empty(t_eval.size)
    e, phi = 0.0, 0.8
    w = rng.standard_normal(t_eval.size) * noise_N * math.sqrt(1 - phi ** 2)
    for n in range(t_eval.size):
        e = phi * e + w[n]
        noise[n] = e
    force = K_F * i + noise
    return make_record("axis-dynamics", {"time [s]": np.round(t_eval, 6), "force [N]": force,
                                         "position [m]": pos}, title="planted case, solve_ivp route",
                       sample_rate_hz="1000")
