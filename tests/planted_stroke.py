"""Seeded random shaker-stroke records with a planted cause, by two routes.

Neither route uses the catalogue's own equations (closed-form linkage and an
FFT over one crank revolution):

* ``time``: the virtual rig simulates the linkage in time, differentiates the
  frame position by finite differences, filters it through the accelerometer,
  adds noise and quantisation, and estimates the fundamental from 2 s runs;
* ``rootfind`` (tests/independent_stroke.py, numpy and scipy alone): the
  linkage is solved point by point with scalar root finds of its own (the
  thesis's numerical route), the fundamental taken by quadrature over the
  crank angle, the low-pass applied as a complex transfer function, noise
  added to the table.

Set-point grids, noise levels, gains and offsets are drawn at random too.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from independent_stroke import rootfind_record
from rigtools.rigs.shaker import TABLE_6_1
from rigtools.virtual_rig import Accelerometer, VirtualShaker

CAUSES = ("mounting-offset", "accelerometer-lowpass", None)


@dataclass(frozen=True)
class Case:
    seed: int
    cause: str | None
    route: str
    h_mm: float
    b_mm: float
    fc_Hz: float | None
    position_noise_mm: float
    accel_noise: float
    gain: float


def _grid(rng):
    nx = int(rng.integers(10, 22))
    x = np.sort(rng.uniform(5.0, 105.0, nx))
    nw = int(rng.integers(4, 9))
    w = np.sort(rng.uniform(30.0, 150.0, nw))
    xx, ww = np.meshgrid(x, w, indexing="ij")
    xx, ww = xx.ravel(), ww.ravel()
    keep = TABLE_6_1.r_d / TABLE_6_1.r_A * xx * 1e-3 * ww**2 < 0.85 * 4 * 9.80665
    return xx[keep], ww[keep]


def draw_cases(n: int, master_seed: int):
    """``n`` cases whose causes are a shuffled balanced list; everything else random."""
    rng = np.random.default_rng(master_seed)
    causes = [CAUSES[i % 3] for i in range(n)]
    rng.shuffle(causes)
    cases = []
    for i, cause in enumerate(causes):
        h = float(rng.uniform(5, 25)) if cause == "mounting-offset" else 0.0
        b = float(rng.uniform(30, 60)) if cause == "mounting-offset" else 45.0
        fc = float(rng.uniform(20, 60)) if cause == "accelerometer-lowpass" else None
        cases.append(Case(int(rng.integers(1 << 30)), cause, ("time", "rootfind")[i % 2], h, b, fc,
                          float(rng.uniform(0.01, 0.05)), float(rng.uniform(0.003, 0.03)),
                          float(rng.uniform(0.9, 1.1))))
    return cases


def make_case_record(case: Case):
    rng = np.random.default_rng(case.seed)
    x, w = _grid(rng)
    geo = TABLE_6_1.with_(h=case.h_mm, b=case.b_mm)
    if case.route == "time":
        rig = VirtualShaker(geometry=geo, seed=case.seed, position_noise_mm=case.position_noise_mm,
                            accelerometer=Accelerometer(gain=case.gain, extra_lowpass_hz=case.fc_Hz,
                                                        noise_m_per_s2=case.accel_noise), run_s=0.5,
                            internal_rate_hz=5000.0)
        return rig.stroke_experiment(x, w, title="planted case")
    return rootfind_record(x, w, case.h_mm, case.b_mm, case.fc_Hz, case.gain, case.accel_noise,
                           case.position_noise_mm, rng)
