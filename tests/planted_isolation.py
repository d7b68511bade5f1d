"""Seeded random ``isolation`` records with a planted cause, made by two routes.

Neither route uses the kind's equations (the exactly sampled loop of
``rigtools.diagnosis.kinds.isolation`` with its base reconstructed from the
reading):

* ``rig``: the lead's virtual platform (:mod:`rigtools.virtual_rig.platform`):
  the two-inertia axis stepped at 4 kHz with Karnopp stick-slip friction,
  conditioned accelerometers (Tustin filters at 4 kHz) with noise and a 16-bit
  converter, the 10000-count encoder, the 1 kHz controller with one sample of
  latency, the torque clipped and converted by a 16-bit DAC; the planted effects
  are its own options (a mode under the top accelerometer, an extra latency in
  steps of 0.25 ms, a lower torque limit, an extra 2nd-order low-pass).
* ``ode`` (tests/independent_isolation.py, numpy and scipy only): a lumped model from the equations of motion, the
  screw and motor inertias on the belt with a smooth (tanh) Coulomb friction,
  integrated by fourth-order Runge-Kutta at 4 kHz together with the analogue
  electronics: the accelerometer on a spring-damper mount (a small mass), the
  AC coupling as an RC stage and the anti-alias filters as Sallen-Key stages;
  sample-and-hold at 1 kHz, white noise and 16-bit steps, an encoder; the
  controller coded here as difference equations (each factor mapped by its own
  bilinear transform); the latency's fraction of a sample integrated exactly
  (the step split where the torque changes).

Friction cases (:func:`draw_friction_cases`) give each route its own friction and
compensation, neither the kind's Coulomb law with its stick rule:

* ``rig``: the axis's direction-dependent Stribeck law with Karnopp stick-slip,
  its levels (Coulomb and static) scaled by 0.5-1.3, against the book's
  compensation of that law (its dead band, the set-point's speed, zero here, below
  0.5 rad/s) at a share of 0.5-1.0, or none but the design's viscous part;
* ``ode``: a smooth law, tanh(w / 0.2 rad/s) [Tc + (Ts - Tc) exp(-|w| / vs)] with an
  exponential Stribeck bump (Tc 0.02-0.08 N m, Ts 1.2-1.6 Tc, vs 2-5 rad/s), the
  screw creeping instead of sticking, against a compensation coded here: the same
  law and the viscous slope at a share of 0.5-1.0 on the controller's filtered
  encoder speed, nothing below 0.5 rad/s, or none but the viscous part.

The truth for ``Tc_Nm`` is the midpoint of the Coulomb and static levels (for the
rig, over both directions): a Coulomb law that kicks the loop at each reversal as
a Stribeck one does lies between the two.

The excitation (a sweep, a multisine or band-limited noise, 1-20 Hz and 2-8 m/s^2;
up to 30-50 Hz where a resonance is planted, which the base must reach), the
noise, the loop's actual gain (its drive) and the top channel's sensitivity are
drawn too.  The planted sizes are drawn inside the range where the paper's loop
stays stable: the design has a 3 dB gain margin and less than half a millisecond
of delay margin, and an upper-base mode below about 110 Hz destabilises it at its
design gain (below 100 Hz at 0.75 of it), so a mode is planted at 100-150 Hz on a
drive with 0.6-0.75 of the design's gain and a latency at 0.25-0.4 ms on a drive at 0.9-1 of it, and a low-pass of 15-40 Hz (which
also takes phase) on one at 0.85-0.98 of it: an
unstable loop leaves no record to diagnose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from independent_isolation import base_motion, ode_record
from rigtools.design.compensation import compensation_torque
from rigtools.design.vibration import paper_design
from rigtools.physics.friction import Friction
from rigtools.records import make_record
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.platform import PlatformHardware, Sensors, VirtualPlatformAxis

#: the causes :func:`draw_cases` plants (friction cases come from :func:`draw_friction_cases`)
LOOP_CAUSES = ("resonance", "time-delay", "command-saturation", "sensor-filter", None)
CAUSES = LOOP_CAUSES[:-1] + ("friction", None)
MAIN = {"resonance": "f_Hz", "time-delay": "delay_s", "command-saturation": "limit_Nm",
        "sensor-filter": "fc_Hz", "friction": "Tc_Nm"}
#: the compensation's dead band [rad/s]: below it the book's compensation reads the set-point's speed
DEAD_BAND_RAD_PER_S = 0.5
TAU = 2 * math.pi
FS = 1000.0


@dataclass(frozen=True)
class Case:
    seed: int
    cause: str | None
    route: str                  # "rig" or "ode"
    excitation: str             # "sweep", "multisine" or "noise"
    f0_Hz: float
    f1_Hz: float
    amplitude: float            # peak base acceleration [m/s^2]
    duration_s: float
    size: float                 # the planted main parameter (nan when clean)
    zeta: float                 # the resonance's damping
    saturation_fraction: float  # of the peak command (saturation only)
    loop_gain: float            # the drive's actual gain over the design's
    top_sensitivity: float      # the top channel's over the base's
    accel_noise: float          # m/s^2 rms
    torque_noise: float         # N m rms (rig)
    coulomb_Nm: float           # residual friction (ode)
    friction_scale: float = 1.0          # friction: the rig's levels over the axis's
    static_ratio: float = 1.0            # friction: Ts / Tc (ode)
    stribeck_rad_per_s: float = 3.0      # friction: the Stribeck speed (ode)
    compensation_share: float = 0.0      # friction: the compensation's share of the law (0: viscous only)

    @property
    def friction_truth_Nm(self) -> float:
        """The midpoint of the Coulomb and static levels the case plants."""
        if self.route == "rig":
            f = axis("y").friction
            return self.friction_scale * 0.25 * (f.Tc_pos_Nm + f.Tc_neg_Nm + f.Ts_pos_Nm + f.Ts_neg_Nm)
        return 0.5 * self.coulomb_Nm * (1.0 + self.static_ratio)


def draw_cases(n: int, master_seed: int, extra_clean: int = 0) -> list[Case]:
    """``n`` cases whose causes are a shuffled balanced list, ``extra_clean`` more clean ones;
    each cause's cases alternate between the routes; everything else random."""
    rng = np.random.default_rng(master_seed)
    causes = [LOOP_CAUSES[i % len(LOOP_CAUSES)] for i in range(n)] + [None] * extra_clean
    rng.shuffle(causes)
    seen: dict = {}
    cases = []
    for cause in causes:
        j = seen[cause] = seen.get(cause, -1) + 1
        excitation = ("sweep", "multisine", "noise")[int(rng.integers(3))]
        f0 = float(rng.uniform(1.0, 3.0))
        # a mode and a latency show where the loop runs out of phase, above the isolation band:
        # the base must reach there (a broadband test); the others get either kind of test
        broad = cause in ("resonance", "time-delay") or rng.uniform() < 0.3
        f1 = float(rng.uniform(30.0, 50.0)) if broad else float(rng.uniform(10.0, 20.0))
        # a latency shows in the loop's response where it works hard: a low-level record leaves
        # it in the noise
        amplitude = float(rng.uniform(4.0, 8.0) if cause == "time-delay" else rng.uniform(2.0, 8.0))
        zeta = float(rng.uniform(0.02, 0.1))
        if cause == "resonance":
            size = rng.uniform(100.0, 150.0)
        elif cause == "time-delay":
            size = rng.uniform(0.25e-3, 0.4e-3)
        elif cause == "sensor-filter":
            size = rng.uniform(15.0, 40.0)
        elif cause == "command-saturation":
            size = math.nan      # the limit follows from the record's peak command
        else:
            size = math.nan
        route = ("rig", "ode")[j % 2]
        if cause == "time-delay" and route == "rig":
            size = 0.25e-3       # the virtual platform steps its latency by quarter milliseconds
        cases.append(Case(int(rng.integers(1 << 30)), cause, route, excitation, f0, f1,
                          amplitude, float(rng.uniform(6.0, 8.0)), float(size), zeta,
                          float(rng.uniform(0.4, 0.8)),
                          # the drive's gain: within the margin that the planted mode or latency
                          # leaves (a mode near 100 Hz needs a drive well below the design's gain)
                          float(rng.uniform(0.6, 0.75) if cause == "resonance" else
                                rng.uniform(0.9, 1.0) if cause == "time-delay" else
                                rng.uniform(0.85, 0.98) if cause == "sensor-filter" else rng.uniform(0.9, 1.08)),
                          float(rng.uniform(0.97, 1.03)), float(rng.uniform(0.005, 0.015)),
                          float(rng.uniform(0.0002, 0.0008)),
                          # a clean case is the design model's axis: viscous friction only
                          0.0 if cause is None else float(rng.uniform(0.0, 0.0006))))
    return cases


def draw_friction_cases(n: int, master_seed: int) -> list[Case]:
    """``n`` friction cases alternating between the routes, everything else random: the levels, the
    compensation (none, or a share of 0.5-1.0: a third of the cases each way at least), the test.

    The static level is drawn no higher than the inertial torque M r |a_b| the base exceeds for a
    tenth of the record: where the screw sticks nearly all the time the upper base rides with the
    lower one -- there is no isolation -- and the instants it breaks away are a matter of chance."""
    rng = np.random.default_rng(master_seed)
    shares = [0.0 if i % 3 == 0 else 1.0 for i in range(n)]
    rng.shuffle(shares)
    p = axis("y")
    f = p.friction
    static_mean = 0.5 * (f.Ts_pos_Nm + f.Ts_neg_Nm)
    cases = []
    for j in range(n):
        excitation = ("sweep", "multisine", "noise")[int(rng.integers(3))]
        f0 = float(rng.uniform(1.0, 3.0))
        # the platform's working band (the paper's 0-10 Hz): above it the friction's kicks, twice a cycle of
        # the base, drive the loop's lightly damped 33 Hz mode, and the record falls out of step with any
        # simulation of it
        f1 = float(rng.uniform(8.0, 12.0))
        share = float(rng.uniform(0.5, 1.0)) * shares[j]
        route = ("rig", "ode")[j % 2]
        case = Case(int(rng.integers(1 << 30)), "friction", route, excitation, f0, f1,
                    float(rng.uniform(3.0, 8.0)), float(rng.uniform(6.0, 8.0)), math.nan, 0.05, 0.0,
                    float(rng.uniform(0.9, 1.08)), float(rng.uniform(0.97, 1.03)),
                    float(rng.uniform(0.005, 0.015)), float(rng.uniform(0.0002, 0.0008)), math.nan,
                    static_ratio=float(rng.uniform(1.2, 1.6)), stribeck_rad_per_s=float(rng.uniform(2.0, 5.0)),
                    compensation_share=share)
        t = np.arange(0.5, case.duration_s, 1e-3)
        reach = p.moving_mass_kg * p.r_m_per_rad * float(np.quantile(np.abs(base_motion(case)(t)), 0.9))
        level = float(rng.uniform(0.5, 1.0))      # of the most the record allows, within the ranges
        if route == "rig":
            scale = min(1.3, max(0.5, level * reach / static_mean))
            case = replace(case, friction_scale=scale, coulomb_Nm=0.0)
        else:
            coulomb = min(0.08, max(0.02, level * reach / case.static_ratio))
            case = replace(case, coulomb_Nm=coulomb)
        cases.append(replace(case, size=case.friction_truth_Nm))
    return cases


def curve_compensation(friction: Friction, share: float):
    """The book's compensation of ``friction`` (``campaign.compensation_for`` for a law of one's own):
    ``share`` times the law, zero inside the dead band."""
    v0 = 0.5 * DEAD_BAND_RAD_PER_S

    def compensation(w: float) -> float:
        a = abs(w)
        if a <= v0:
            return 0.0
        return share * min((a - v0) / v0, 1.0) * compensation_torque(w, friction, v_band_rad_per_s=1e-3)
    return compensation


# --------------------------------------------------------------------------------------------
# route 1: the lead's virtual platform


def _rig_record(case: Case, limit_Nm=None):
    p = axis("y")
    d = paper_design("y")
    c = p.c_Nms
    friction = Friction(0.0, 0.0, c, 0.0, 0.0, c, p.friction.vs_rad_per_s)   # a linear axis
    compensation = None
    if case.cause == "friction":
        f, k = p.friction, case.friction_scale
        friction = Friction(k * f.Tc_pos_Nm, k * f.Ts_pos_Nm, f.c_pos_Nms, k * f.Tc_neg_Nm, k * f.Ts_neg_Nm,
                            f.c_neg_Nms, f.vs_rad_per_s)
        if case.compensation_share:
            compensation = curve_compensation(friction, case.compensation_share)
    kw = {}
    if case.cause == "resonance":
        kw = dict(resonance_Hz=case.size, resonance_zeta=case.zeta)
    elif case.cause == "time-delay":
        kw = dict(extra_delay_s=case.size)
    elif case.cause == "sensor-filter":
        kw = dict(sensor_filter_Hz=case.size)
    if limit_Nm is not None:
        kw["torque_limit_Nm"] = limit_Nm
    hw = PlatformHardware(p, friction=friction, torque_noise_Nm=case.torque_noise,
                          sensors=Sensors(accel_noise_m_per_s2=case.accel_noise, conditioning=d.conditioning), **kw)
    rig_design = d.with_(mu_Nm_per_m_s2=case.loop_gain * d.mu_Nm_per_m_s2)
    run = VirtualPlatformAxis(hw, rig_design, compensation, seed=case.seed).run(case.duration_s, base=base_motion(case))
    return run.time, run.base, run.top, run.command


# --------------------------------------------------------------------------------------------
# route 2: equations of motion and analogue electronics, integrated in tests/independent_isolation.py


def make_case_record(case: Case):
    """The record of ``case``; for a saturation, the limit is ``saturation_fraction`` of the peak
    command of the same run without it (the command as the route's controller computed it)."""
    route = _rig_record if case.route == "rig" else ode_record
    limit = None
    if case.cause == "command-saturation":
        t, _, _, cmd = route(case)
        limit = case.saturation_fraction * float(np.max(np.abs(cmd[t >= 0.25])))
    t, base, top, _ = route(case, limit)
    rec = make_record("isolation", {"time [s]": np.round(t, 6), "base [m/s^2]": base,
                                    "top [m/s^2]": case.top_sensitivity * top},
                      title=f"planted case, {case.route} route", axis="y", design="paper", sample_rate_hz="1000")
    return rec, limit
