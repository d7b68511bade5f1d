"""Seeded random ``axis-dynamics`` records with a planted cause, made by two routes.

Neither route uses the catalogue's equations (inverse dynamics of filtered
encoder readings, sign(v), a Gaussian Stribeck hump, the belt's G(s)):

* ``rig``: the virtual platform axis (:mod:`rigtools.virtual_rig.platform_axis`):
  two inertias on a belt or one rigid inertia, Karnopp stick-slip friction at
  the screw, a drive whose current loop lags and whose current sensor is noisy
  and quantised, a truncating 10000-count encoder on the motor, a digital PID at
  1 kHz with one sample of latency;
* ``ivp``: a continuous model integrated by ``scipy.integrate.solve_ivp``
  (LSODA): a current-controlled motor (a first-order current loop) under a
  continuous cascade controller (P position loop with speed feedforward, PI speed
  loop on the true speed of the motor), smooth friction (tanh over 0.5 mm/s), the belt as two
  masses on a spring and damper, the load's own spring and a constant load force;
  sampled at 1 kHz, the encoder rounded to its own count (1 or 5 um), the current
  read with AR(1) noise.

The cause and its size, the mass and viscous coefficient, the excitation
(multisine, random or chirp; a slow traverse with a sway for Stribeck friction,
which shows only at low speed; a traverse with a broadband motion on top for the belt), the noise and the route are all drawn from a seeded generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from rigtools.rigs.platform import axis
from rigtools.records import make_record
from rigtools.virtual_rig.platform_axis import (AxisHardware, Drive, PositionController, VirtualAxis,
                                                chirp_reference, friction_from_forces, multisine_reference,
                                                random_reference, traverse_reference)

CAUSES = ("coulomb", "force-offset", "stribeck", "spring", "belt-resonance", "coulomb+force-offset", None)
MAIN = {"coulomb": "Fc_N", "force-offset": "F0_N", "stribeck": "Fs_N", "spring": "k_N_per_m",
        "belt-resonance": "f_Hz", "coulomb+force-offset": "Fc_N"}
DURATION_S = 6.0
TAU = 2 * math.pi


@dataclass(frozen=True)
class Case:
    seed: int
    cause: str | None
    route: str            # "rig" or "ivp"
    excitation: str       # "multisine", "random", "chirp" or "traverse"
    mass_kg: float
    c_Ns_per_m: float
    Fc_N: float
    F0_N: float
    Fs_N: float
    vs_m_per_s: float
    k_N_per_m: float
    f_Hz: float           # the screw side on the belt against the motor [Hz] (nan: rigid)
    screw_ratio: float
    noise_N: float

    @property
    def free_Hz(self) -> float:
        """The belt's free-free frequency (motor torque-free), f_Hz / sqrt(1 - rho)."""
        return self.f_Hz / math.sqrt(1.0 - self.screw_ratio)

    @property
    def size(self) -> float:
        """The planted value of the cause's main parameter."""
        return {"coulomb": self.Fc_N, "force-offset": self.F0_N, "stribeck": self.Fs_N,
                "spring": self.k_N_per_m, "belt-resonance": self.f_Hz,
                "coulomb+force-offset": self.Fc_N}.get(self.cause, math.nan)


def draw_cases(n_per_cause: int, master_seed: int, clean: int = 6) -> list[Case]:
    """``n_per_cause`` cases of each planted cause and ``clean`` clean ones, shuffled; each cause's
    cases alternate between the routes from a random start; the rest is random."""
    rng = np.random.default_rng(master_seed)
    causes = [c for c in CAUSES if c is not None for _ in range(n_per_cause)] + [None] * clean
    rng.shuffle(causes)
    first = {c: int(rng.integers(2)) for c in CAUSES}
    seen: dict = {}
    cases = []
    for cause in causes:
        j = seen[cause] = seen.get(cause, -1) + 1
        route = ("rig", "ivp")[(first[cause] + j) % 2]
        Fc = F0 = Fs = k = 0.0
        vs = 0.0127
        f_belt, rho = math.nan, math.nan
        if cause in ("coulomb", "coulomb+force-offset"):
            Fc = float(rng.uniform(5.0, 30.0))
        if cause in ("force-offset", "coulomb+force-offset"):
            F0 = float(rng.uniform(3.0, 15.0) * rng.choice([-1.0, 1.0]))
        if cause == "stribeck":
            Fs = float(rng.uniform(10.0, 30.0))
            vs = float(rng.uniform(0.006, 0.02))
        if cause == "spring":
            k = float(rng.uniform(400.0, 3000.0))
        if cause == "belt-resonance":
            f_belt = float(rng.uniform(10.0, 30.0))
            rho = float(rng.uniform(0.75, 0.92))
            Fc = float(rng.uniform(0.0, 3.0))       # a little friction, as a real axis has
        if cause == "belt-resonance":
            excitation = "traverse"
        elif cause == "stribeck":
            excitation = "slow"              # slow sliding: where the hump is
        else:
            excitation = ("multisine", "random", "chirp")[int(rng.integers(3))]
        cases.append(Case(int(rng.integers(1 << 30)), cause, route, excitation, float(rng.uniform(6.0, 16.0)),
                          float(rng.uniform(50.0, 250.0)), Fc, F0, Fs, vs, k, f_belt, rho,
                          float(rng.uniform(0.3, 1.0) if cause == "belt-resonance" else rng.uniform(0.5, 2.0))))
    return cases


def _reference(case: Case, rng):
    if case.excitation == "multisine":
        lines = np.sort(rng.uniform(0.2, 3.5, int(rng.integers(4, 8))))
        return multisine_reference(lines, float(rng.uniform(0.015, 0.04)), seed=int(rng.integers(1 << 30)))
    if case.excitation == "random":
        return random_reference(float(rng.uniform(1.5, 4.0)), float(rng.uniform(0.008, 0.02)), DURATION_S,
                                seed=int(rng.integers(1 << 30)))
    if case.excitation == "chirp":
        return chirp_reference(0.3, float(rng.uniform(5.0, 10.0)), DURATION_S, float(rng.uniform(2.0, 5.0)),
                               max_amplitude_m=0.03)
    if case.excitation == "slow":
        # the speed swings between 0.2 and 1.8 times its mean, the mean 2-3 times vs: through the hump
        # and beyond it, where the friction has gone
        speed = case.vs_m_per_s * float(rng.uniform(2.0, 3.0))
        f_sway = float(rng.uniform(0.4, 0.8))
        sway = multisine_reference([f_sway], 0.8 * speed / (TAU * f_sway), seed=int(rng.integers(1 << 30)))
        return traverse_reference(speed, 0.01, DURATION_S, corner_s=0.2, extra=sway)
    wiggle = random_reference(float(rng.uniform(25.0, 40.0)), float(rng.uniform(1e-4, 2e-4)), DURATION_S,
                              seed=int(rng.integers(1 << 30)))
    return traverse_reference(float(rng.uniform(0.04, 0.06)), 0.04, DURATION_S, extra=wiggle)


def _rig_record(case: Case):
    rng = np.random.default_rng(case.seed)
    base = axis("x")
    r2 = base.r_m_per_rad ** 2
    rigid = case.cause != "belt-resonance"
    if rigid:
        p = base.with_(moving_mass_kg=case.mass_kg - (base.J_screw_kgm2 + base.J_motor_kgm2) / r2)
    else:
        # J* = rho M r^2 (screw and moving mass), J_m* = (1 - rho) M r^2
        p = base.with_(moving_mass_kg=case.screw_ratio * case.mass_kg - base.J_screw_kgm2 / r2,
                       J_motor_kgm2=(1.0 - case.screw_ratio) * case.mass_kg * r2)
    fs_level = case.Fs_N if case.cause == "stribeck" else case.Fc_N
    friction = friction_from_forces(p, case.Fc_N, fs_level, case.c_Ns_per_m, case.vs_m_per_s)
    drive = Drive(current_lag_s=float(rng.uniform(1e-4, 4e-4)), torque_noise_Nm=0.002,
                  current_noise_N=case.noise_N, force_offset_N=case.F0_N, force_lsb_N=0.25)
    hw = AxisHardware(p, friction=friction, rigid=rigid,
                      belt_frequency_Hz=None if rigid else case.free_Hz, belt_damping=float(rng.uniform(0.01, 0.05)),
                      spring_N_per_m=case.k_N_per_m, spring_rest_m=float(rng.uniform(-0.002, 0.002)), drive=drive)
    controller = PositionController.design(case.mass_kg, bandwidth_Hz=float(rng.uniform(3.0, 6.0)),
                                           damping=float(rng.uniform(0.6, 0.9)))
    return VirtualAxis(hw, seed=case.seed).record(_reference(case, rng), DURATION_S, controller,
                                                  title="planted case, virtual axis")


def _ivp_record(case: Case):
    rng = np.random.default_rng(case.seed)
    ref = _reference(case, rng)
    M, c = case.mass_kg, case.c_Ns_per_m
    belt = case.cause == "belt-resonance"
    rho = case.screw_ratio if belt else 1.0
    m1, m2 = M * (1.0 - rho), M * rho
    if belt:
        w0 = TAU * case.free_Hz
        kb = w0 ** 2 * m1 * m2 / M
        cb = 2 * float(rng.uniform(0.01, 0.05)) * w0 * m1 * m2 / M
    eps = 5e-4
    Fc, Fs, vs = case.Fc_N, case.Fs_N, case.vs_m_per_s
    load = case.F0_N                         # a constant load force: the drive supplies it
    k_sp, x_rest = case.k_N_per_m, float(rng.uniform(-0.002, 0.002))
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
        return Fc * th + (Fs * th * math.exp(-(v / vs) ** 2) if Fs else 0.0) + c * v

    # the reference as a smooth curve through its 1 kHz samples (a set point that a controller
    # differentiates must not jump), tabulated at 0.1 ms
    t1 = np.arange(int(round((DURATION_S + 0.1) / dt))) * dt
    spline = CubicSpline(t1, np.asarray(ref(t1), dtype=float))
    tg = np.arange(int(round((DURATION_S + 0.05) / h))) * h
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
    t_eval = np.arange(int(round(DURATION_S / dt))) * dt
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
    w = rng.standard_normal(t_eval.size) * case.noise_N * math.sqrt(1 - phi ** 2)
    for n in range(t_eval.size):
        e = phi * e + w[n]
        noise[n] = e
    force = K_F * i + noise
    return make_record("axis-dynamics", {"time [s]": np.round(t_eval, 6), "force [N]": force,
                                         "position [m]": pos}, title="planted case, solve_ivp route",
                       sample_rate_hz="1000")


def make_case_record(case: Case):
    return _rig_record(case) if case.route == "rig" else _ivp_record(case)
