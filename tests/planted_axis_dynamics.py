"""Seeded random ``axis-dynamics`` records with a planted cause, made by two routes.

Neither route uses the catalogue's inverse dynamics (filtered encoder readings,
sign(v), the belt's G(s)); the rig's friction is the package's law (a Gaussian
Stribeck hump, as the catalogue's), the second route's its own (a tanh-exponential hump):

* ``rig``: the virtual platform axis (:mod:`rigtools.virtual_rig.platform_axis`):
  two inertias on a belt or one rigid inertia, Karnopp stick-slip friction at
  the screw, a drive whose current loop lags and whose current sensor is noisy
  and quantised, a truncating 10000-count encoder on the motor, a digital PID at
  1 kHz with one sample of latency;
* ``ivp`` (tests/independent_axis_dynamics.py, numpy and scipy alone): a continuous
  model integrated by ``scipy.integrate.solve_ivp`` (LSODA): a current-controlled motor
  under a continuous cascade controller, smooth friction (tanh over 0.5 mm/s, a
  tanh-exponential Stribeck hump, not the catalogue's Gaussian), the belt as two masses
  on a spring and damper, the load's own spring and a constant load force; sampled at
  1 kHz, the encoder rounded to its own count (1 or 5 um), the current read with AR(1)
  noise.

The cause and its size, the mass and viscous coefficient, the excitation
(multisine, random or chirp; a slow traverse with a sway for Stribeck friction,
which shows only at low speed; a traverse with a broadband motion on top for the belt), the noise and the route are all drawn from a seeded generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from independent_axis_dynamics import Plant, ivp_record
from rigtools.rigs.platform import axis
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
    belt = case.cause == "belt-resonance"
    plant = Plant(case.mass_kg, case.c_Ns_per_m, case.Fc_N, case.Fs_N, case.vs_m_per_s, case.F0_N, case.k_N_per_m,
                  case.screw_ratio if belt else 1.0, case.free_Hz if belt else None)
    return ivp_record(plant, ref, DURATION_S, case.noise_N, rng)


def make_case_record(case: Case):
    return _rig_record(case) if case.route == "rig" else _ivp_record(case)
