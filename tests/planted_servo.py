"""Seeded random ``servo`` records with a planted cause, made by two routes.

Neither route uses the catalogue's equations (the sampled first-order lag with
Coulomb friction, a hard speed clip, a play operator and a two-part delay):

* ``rig``: the virtual servo (:mod:`rigtools.virtual_rig.servo`): a DC motor with
  its armature circuit, tanh Coulomb friction and a random load torque, driven
  by a back-EMF speed loop whose output stage saturates at the supply rails,
  stepped at 1 kHz; backlash in the screw, a transport delay of the command, a
  polarity-dependent servo gain; the potentiometer read by a 16-bit DAQ.
* ``force``: :mod:`independent_servo`, written with numpy and scipy alone: a
  voltage amplifier clipped at its rails drives a DC motor's armature (back-EMF
  damping), the motor, screw and carriage are one mass with viscous damping and
  Coulomb friction with stiction (stick-slip by events of ``solve_ivp``), the carriage
  follows the nut through a compliant contact across the backlash gap, the delay
  splits each sample interval, and the potentiometer is its own (white noise, 16-bit
  steps).

The cause, its size, the servo's gain and time constant, the excitation (random
command steps in open loop or P control to random set points), the noise and the
load are all drawn from a seeded generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from independent_servo import carriage_record
from rigtools.virtual_rig.servo import PController, Potentiometer, RandomSteps, ServoHardware, VirtualServo

CAUSES = ("dead-zone", "velocity-saturation", "backlash", "time-delay", "asymmetric-gain", None)
MAIN = {"dead-zone": "u0_V", "velocity-saturation": "vmax_mm_per_s", "backlash": "width_mm",
        "time-delay": "delay_s", "asymmetric-gain": "k_neg_ratio"}


@dataclass(frozen=True)
class Case:
    seed: int
    cause: str | None
    route: str           # "rig" or "force"
    experiment: str      # "steps" or "pcontrol"
    size: float          # the planted value of the cause's main parameter (nan when clean)
    k_mm_per_Vs: float
    tau_s: float
    noise_mm: float
    load: float          # relative size of the random load (0..1)
    duration_s: float


def draw_cases(n: int, master_seed: int, extra_clean: int = 0) -> list[Case]:
    """``n`` cases whose causes are a shuffled balanced list, and ``extra_clean`` more clean ones
    among them; each cause's cases alternate between the routes (and, from a random start,
    between the excitations); the rest is random."""
    rng = np.random.default_rng(master_seed)
    causes = [CAUSES[i % len(CAUSES)] for i in range(n)] + [None] * extra_clean
    rng.shuffle(causes)
    cases = []
    seen: dict = {}
    first_excitation = {c: int(rng.integers(2)) for c in CAUSES}
    for cause in causes:
        j = seen[cause] = seen.get(cause, -1) + 1
        if cause == "dead-zone":
            size = rng.uniform(0.25, 1.0)
        elif cause == "velocity-saturation":
            size = rng.uniform(15.0, 30.0)
        elif cause == "backlash":
            size = rng.uniform(0.4, 2.5)
        elif cause == "time-delay":
            size = rng.uniform(0.03, 0.15)
        elif cause == "asymmetric-gain":
            size = rng.uniform(0.6, 0.85) if rng.uniform() < 0.5 else rng.uniform(1.2, 1.6)
        else:
            size = math.nan
        cases.append(Case(int(rng.integers(1 << 30)), cause, ("rig", "force")[j % 2],
                          ("steps", "pcontrol")[(first_excitation[cause] + j // 2) % 2], float(size),
                          float(rng.uniform(6.0, 10.0)), float(rng.uniform(0.05, 0.10)),
                          float(rng.uniform(0.015, 0.06)), float(rng.uniform(0.0, 1.0)),
                          float(rng.uniform(30.0, 40.0))))
    return cases


def _controller(case: Case, rng, rate_hz=100.0):
    """The excitation: random steps (levels scaled to the servo's gain) or P control."""
    saturate = case.cause == "velocity-saturation"
    if case.experiment == "steps":
        top_speed = (rng.uniform(1.5, 2.2) * case.size) if saturate else rng.uniform(18.0, 28.0)
        high = min(top_speed / case.k_mm_per_Vs, 9.5)
        low = rng.uniform(0.1, 0.3) if case.cause == "dead-zone" else 0.3
        return RandomSteps(rng, low, high, hold_s=(0.3, rng.uniform(1.0, 2.0)), rate_hz=rate_hz)
    gain = rng.uniform(0.2, 0.4) * 8.0 / case.k_mm_per_Vs
    step = (15.0, 35.0) if saturate else (3.0, 12.0)
    times, values, t, r = [], [], 0.0, 55.0
    while t < case.duration_s:
        s = rng.uniform(*step) * (1.0 if rng.uniform() < 0.5 else -1.0)
        if not 20.0 <= r + s <= 90.0:
            s = -s
        r = float(np.clip(r + s, 20.0, 90.0))
        times.append(t)
        values.append(r)
        t += rng.uniform(1.0, 3.0)
    times, values = np.array(times), np.array(values)
    return PController(lambda tt: float(values[np.searchsorted(times, tt, side="right") - 1]), gain)


def _rig_record(case: Case):
    rng = np.random.default_rng(case.seed)
    kw = dict(dead_zone_V=0.0, velocity_limit_mm_per_s=float(rng.uniform(50.0, 70.0)),
              load_torque_rms_Nm=0.004 * case.load)
    if case.cause == "dead-zone":
        kw["dead_zone_V"] = case.size
    elif case.cause == "velocity-saturation":
        kw["velocity_limit_mm_per_s"] = case.size
    elif case.cause == "backlash":
        kw["backlash_mm"] = case.size
    elif case.cause == "time-delay":
        kw["delay_s"] = case.size
    elif case.cause == "asymmetric-gain":
        kw["negative_gain_ratio"] = case.size
    hw = ServoHardware.design(case.k_mm_per_Vs, case.tau_s, **kw)
    pot = Potentiometer(noise_V=case.noise_mm / 12.1)
    rig = VirtualServo(hardware=hw, potentiometer=pot, seed=case.seed, start_mm=float(rng.uniform(40, 70)))
    return rig.run(_controller(case, rng), case.duration_s, title="planted case, virtual rig")


def make_case_record(case: Case):
    return _rig_record(case) if case.route == "rig" else carriage_record(case)
