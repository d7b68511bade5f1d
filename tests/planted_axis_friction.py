"""Seeded random axis-friction records with a planted cause, by two routes.

Neither route evaluates the catalogue's model (Gaussian Stribeck hump on a
Coulomb + viscous line, read as an exact steady torque):

* ``rig``: the virtual friction rig simulates constant-velocity runs in time
  (two-inertia axis with its belt, Karnopp stick-slip, a PI speed loop on a
  quantised motor encoder, cogging and ripple, a noisy 12-bit torque reading,
  run-to-run scatter of the friction, misalignment that makes the friction grow
  along the stroke) and averages each run over a window;
* ``smooth`` (tests/independent_axis_friction.py, numpy alone): a smooth steady law,
  ``tanh(v / eps) [Tc + (Ts - Tc) / (1 + (|v|/vs)^k)] + c v`` with a rational (not
  Gaussian) Stribeck decay of random order k, on a uniformly drawn speed grid with
  unequal counts per direction, multiplicative and additive noise.

The planted asymmetry is either the misalignment mechanism of Chapter 10 (the whole
law of one direction scaled by one ratio) or the slopes alone.  Friction levels,
hump, Stribeck speed, offset, noise, grid and route are drawn from a seeded
generator.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from independent_axis_friction import DirectionalLaw, smooth_record
from rigtools.physics.friction import Friction
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.platform_friction import FrictionTestRig, Misalignment

#: The planted causes: one cause, the paper's pair, or nothing.
PLANTS = ("stribeck", "asymmetric-friction", "torque-offset", "stribeck+asymmetric-friction", None)


@dataclass(frozen=True)
class Case:
    seed: int
    plant: str | None
    route: str
    friction: Friction
    asymmetry: str | None        # "ratio" or "slopes"
    T0_Nm: float
    misalignment_gain: float
    noise: float                 # relative scatter (rig: run-to-run; smooth: multiplicative)

    @property
    def causes(self) -> tuple[str, ...]:
        return tuple(self.plant.split("+")) if self.plant else ()

    @property
    def cause(self):
        """The planted cause for the shared clean-case count (None when clean)."""
        return self.plant


def _draw_friction(rng, plant):
    tc = float(rng.uniform(0.03, 0.10))
    c = float(rng.uniform(0.8e-3, 2.0e-3))
    causes = plant.split("+") if plant else []
    ts = tc * float(rng.uniform(1.3, 2.0)) if "stribeck" in causes else tc
    vs = float(rng.uniform(2.0, 8.0))
    asym = None
    f = Friction(tc, ts, c, tc, ts, c, vs)
    if "asymmetric-friction" in causes:
        asym = "ratio" if rng.uniform() < 0.6 else "slopes"
        rho = float(rng.choice([-1, 1]) * rng.uniform(0.2, 0.4))
        k = 1.0 + rho if rho > 0 else 1.0 / (1.0 - rho)
        if asym == "ratio":
            f = Friction(tc, ts, c, tc * k, ts * k, c * k, vs)
        else:
            f = Friction(tc, ts, c, tc, ts, c * k, vs)
    return f, asym


def draw_cases(n: int, master_seed: int, clean: int = 8):
    """``n`` cases: ``clean`` without a cause, the rest a shuffled balanced list of the plants."""
    rng = np.random.default_rng(master_seed)
    plants = [None] * clean + [PLANTS[i % 4] for i in range(n - clean)]
    rng.shuffle(plants)
    cases = []
    for i, plant in enumerate(plants):
        f, asym = _draw_friction(rng, plant)
        t0 = (float(rng.choice([-1, 1]) * rng.uniform(0.006, 0.02)) if plant == "torque-offset" else 0.0)
        gain = float(rng.uniform(0.0, 0.1)) if asym else float(rng.uniform(0.0, 0.02))
        route = ("rig", "smooth")[i % 2]
        noise = float(rng.uniform(0.005, 0.015))
        cases.append(Case(int(rng.integers(1 << 30)), plant, route, f, asym, t0, gain, noise))
    return cases


def truths(case: Case) -> dict:
    """The planted values of the parameters the tests check."""
    f = case.friction
    return {"Ts_Nm": f.Ts_pos_Nm, "c_neg_Nms": f.c_neg_Nms, "T0_Nm": case.T0_Nm}


def _rig_record(case: Case, rng):
    n = int(rng.integers(12, 19))
    lo, hi = float(rng.uniform(0.5, 1.5)), float(rng.uniform(90.0, 150.0))
    pos = np.geomspace(lo, hi, n) * np.exp(rng.normal(0, 0.05, n))
    neg = -np.geomspace(lo, hi, n) * np.exp(rng.normal(0, 0.05, n))
    speeds = np.clip(np.abs(np.concatenate([neg, pos])), 0.4, 150.0) * np.sign(np.concatenate([neg, pos]))
    rig = FrictionTestRig(axis=axis("x"), friction=case.friction, seed=case.seed,
                          misalignment=Misalignment(aligned_at_m=float(rng.uniform(-0.06, 0.06)),
                                                    gain=case.misalignment_gain),
                          torque_offset_Nm=case.T0_Nm, run_to_run=case.noise,
                          torque_noise_Nm=float(rng.uniform(0.001, 0.005)),
                          cogging_Nm=float(rng.uniform(0.0, 0.006)), ripple_fraction=float(rng.uniform(0.0, 0.03)))
    return rig.constant_velocity_test(speeds, repeats=2, title="planted case, rig route")


def _smooth_record(case: Case, rng):
    f = case.friction
    law = DirectionalLaw(f.Tc_pos_Nm, f.Ts_pos_Nm, f.c_pos_Nms, f.Tc_neg_Nm, f.Ts_neg_Nm, f.c_neg_Nms,
                         f.vs_rad_per_s)
    return smooth_record(law, case.T0_Nm, case.noise, rng)


def make_case_record(case: Case):
    rng = np.random.default_rng(case.seed)
    return _rig_record(case, rng) if case.route == "rig" else _smooth_record(case, rng)
