"""The records of ``data/``: how each is made, in one place.

``scripts/make_data.py`` writes them; the tests check their checksums.  Each
entry names the file, the virtual rig that writes it and a sentence on how.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from rigtools.design.vibration import paper_design
from rigtools.physics.friction import Friction
from rigtools.records import Record, make_record, save_record
from rigtools.rigs.platform import axis
from rigtools.rigs.shaker import TABLE_6_1
from rigtools.virtual_rig.components import inverter_experiment, potentiometer_calibration
from rigtools.virtual_rig.shaker import Accelerometer, VirtualShaker
from rigtools.virtual_rig.mount import DASHPOT_RIG, ROLL_DAMPER_RIG, SECOND_MODE_RIG, STIFFENING_RIG
from rigtools.virtual_rig.frame import FrameRig, InverterMotor, ReferenceExciter
from rigtools.virtual_rig.servo import ServoHardware, VirtualServo
from rigtools.virtual_rig.platform_friction import FRICTION_CLEAN_RIG, FRICTION_OFFSET_RIG, FRICTION_X_RIG
from rigtools.virtual_rig.campaign import TESTS, run_test
from rigtools.virtual_rig.platform import PlatformHardware, VirtualPlatformAxis, sweep_base
from rigtools.virtual_rig.platform_axis import (axis_belt_record, axis_clean_record, axis_stribeck_record, axis_x_record,
                            axis_z_balance_record)

__all__ = ["DATASETS", "Dataset", "STROKE_RIG", "write_all"]

#: The shaker as the book's virtual rig builds it: Table 6.1's geometry with the
#: actuator 17 mm off the rocker line, an actuator whose retracted length is
#: 247 mm instead of the manual's 245 mm (the reading is 2 mm short), and an
#: accelerometer channel at 0.449 V/g where the software assumes 0.5 V/g.  The
#: last two are chosen so that the thesis's calibration (5.49) of this record
#: gives Table 6.4's a_x = -0.0203 and b_x = 6.75 mm.
STROKE_RIG = VirtualShaker(geometry=TABLE_6_1, position_offset_mm=2.0,
                           accelerometer=Accelerometer(gain=0.897), seed=7)


def _isolation_record(title: str, seed: int, f1_Hz: float = 10.0, **planted) -> Record:
    """An ``isolation`` record of the virtual y axis under the paper's design: a 3 Hz..f1 sweep of
    6 m/s^2 over 7.5 s (8 s recorded), the axis's friction reduced to the viscous part the design
    compensates, a 0.5 mN m torque ripple, the default accelerometers; ``planted`` goes to the
    hardware (resonance_Hz, extra_delay_s, torque_limit_Nm, sensor_filter_Hz)."""
    p = axis("y")
    c = p.c_Nms
    hw = PlatformHardware(p, friction=Friction(0.0, 0.0, c, 0.0, 0.0, c, p.friction.vs_rad_per_s),
                          torque_noise_Nm=0.0005, **planted)
    run = VirtualPlatformAxis(hw, paper_design("y"), seed=seed).run(8.0, base=sweep_base(3.0, f1_Hz, 7.5, 6.0))
    return make_record("isolation", {"time [s]": run.time.round(6), "base [m/s^2]": run.base, "top [m/s^2]": run.top},
                       title=title, axis="y", design="paper", sample_rate_hz="1000",
                       source=f"virtual platform, seed {seed}")


def _isolation_friction_record(seed: int) -> Record:
    """The paper's test 4 on the virtual platform, friction and compensation as the campaign has them."""
    run = run_test(4, seed=seed).run
    return make_record("isolation", {"time [s]": run.time.round(6), "base [m/s^2]": run.base, "top [m/s^2]": run.top},
                       title=f"paper test 4 ({TESTS[4].title}) with the axis's friction and its compensation",
                       axis="y", design="paper", sample_rate_hz="1000", source=f"virtual platform, seed {seed}")


@dataclass(frozen=True)
class Dataset:
    """One record of ``data/``.

    Attributes
    ----------
    path : str
        Its path under ``data/``.
    how : str
        How it is made, for ``data/README.md``.
    make : callable
        Makes the record.
    """

    path: str
    how: str
    make: Callable[[], Record]


DATASETS = (
    Dataset("shaker/potentiometer.csv",
            "Thesis Fig. 6.1: potentiometer voltage (16-bit DAQ, 2 mV noise) against the stroke read off a "
            "ruler (0.5 mm divisions, 0.3 mm parallax) at strokes 0..100 mm, with Table 6.2's K_s = 12.1 mm/V "
            "and b_s = 0.64 mm (seed 1).",
            potentiometer_calibration),
    Dataset("shaker/inverter.csv",
            "Thesis Fig. 6.2: frame frequency estimated from 2 s accelerometer runs of the virtual shaker "
            "against the inverter's control signal 0.5..4 V, with Table 6.3's a_omega = -0.090 and "
            "b_omega = 1.66 rad/s and a run-to-run slip of 0.25 rad/s rms (seed 1).",
            inverter_experiment),
    Dataset("shaker/stroke.csv",
            "Thesis Fig. 6.3: peak frame acceleration at the fundamental on a grid of carriage position "
            "x = 5..105 mm and speed omega = 30..150 rad/s (points above 0.85 x 4 g left out), 2 s runs at "
            "1 kHz, from the virtual shaker with the actuator mounted 17 mm off the rocker line (Table 6.1), "
            "a 2 mm carriage-reading offset and a 0.897 accelerometer gain (seed 7).",
            lambda: STROKE_RIG.stroke_experiment(
                title="peak frame acceleration over the operating range (thesis Fig. 6.3)")),
    Dataset("shaker/stroke_inline.csv",
            "The same experiment on the shaker as drawn: actuator on the rocker line (h = 0), exact reading "
            "and gain; a clean record, on which the diagnosis must find nothing (seed 8).",
            lambda: VirtualShaker(geometry=TABLE_6_1.in_line, seed=8).stroke_experiment(
                title="peak frame acceleration, actuator in line with the rocker")),
    Dataset("shaker/frame.csv",
            "The frame accelerometer in time, 2 s at 1 kHz, at x = 60 mm and omega = 100 rad/s on the stroke "
            "rig (h = 17 mm, 0.897 gain, gravity along the axis), the motor's speed rippling by 1.5 % at twice "
            "its slip frequency (slip 0.03, four poles: 1.97 Hz) (seed 21).",
            lambda: FrameRig(STROKE_RIG.with_(seed=21), InverterMotor.slip_beat(100.0, 0.03, 0.015)).record(
                60.0, 100.0, title="frame acceleration at x = 60 mm, omega = 100 rad/s")),
    Dataset("shaker/frame_saturated.csv",
            "The same at x = 80 mm and omega = 115 rad/s, where the reading (with gravity) passes the "
            "accelerometer's +4 g; speed ripple 1 % at twice the slip frequency (seed 22).",
            lambda: FrameRig(STROKE_RIG.with_(seed=22), InverterMotor.slip_beat(115.0, 0.03, 0.01)).record(
                80.0, 115.0, title="frame acceleration at x = 80 mm, omega = 115 rad/s, beyond the sensor's range")),
    Dataset("shaker/frame_reference.csv",
            "The same accelerometer channel on a calibration exciter (a Scotch yoke: a pure 2 mm sinusoidal "
            "stroke at 100 rad/s, speed-controlled): a one-tone record, on which the diagnosis must find "
            "nothing (seed 23).",
            lambda: ReferenceExciter(STROKE_RIG.accelerometer, seed=23).record(
                2.0, 100.0, title="the frame accelerometer on a calibration exciter, 2 mm at 100 rad/s")),
    Dataset("mount/roll_damper.csv",
            "The gimbal's mount (book's choice): 8 Hz springs, zeta = 0.05 and a roll damper of 0.4 m/s^2 per kg "
            "(dry friction, smooth tanh law); stepped sine 3-24 Hz at base levels 0.25-2 m/s^2, 1.5 s settling "
            "and 1 s runs at 1 kHz, amplitudes at the fundamental from two accelerometers (seed 21).",
            lambda: ROLL_DAMPER_RIG.stepped_sine(title="the gimbal's mount: four springs and a roll damper")),
    Dataset("mount/dashpot.csv",
            "The same springs with a dashpot, zeta = 0.12, no roll damper: a linear mount, on which the diagnosis "
            "must find nothing (seed 22).",
            lambda: DASHPOT_RIG.stepped_sine(title="springs and a dashpot: a linear mount")),
    Dataset("mount/stiffening.csv",
            "A dashpot mount (zeta = 0.08) whose springs stiffen, k3 = 2e7 1/(m^2 s^2) per unit mass (seed 23).",
            lambda: STIFFENING_RIG.stepped_sine(title="springs that stiffen with deflection")),
    Dataset("mount/second_mode.csv",
            "A dashpot mount (zeta = 0.08) with a second mode: 15 % of the payload on its own spring at 17 Hz, "
            "zeta2 = 0.04 (seed 24).",
            lambda: SECOND_MODE_RIG.stepped_sine(title="a mount with a second mode at 17 Hz")),
    Dataset("servo/static_velocity.csv",
            "Thesis 6.5.1: the static-velocity test on the virtual carriage servo (LA12 DC motor, back-EMF speed "
            "loop without tachometer, Coulomb friction worth a 0.6 V dead zone, 40 mm/s limit, k = 8 mm/(V s), "
            "tau = 0.07 s): constant commands +-0.3..3.5 V, each held for about 30 mm of travel, the carriage "
            "re-centred by P control in between; potentiometer on a 16-bit DAQ at 100 Hz (seed 21).",
            lambda: VirtualServo(seed=21).static_velocity_experiment(
                levels_V=(0.3, 0.5, 0.7, 0.9, 1.2, 1.6, 2.0, 2.5, 3.0, 3.5), recentre_s=1.5)),
    Dataset("servo/steps.csv",
            "The same servo, 40 s of random command steps 0.3-3 V (and some zeros) held 0.3-1.5 s in random "
            "directions, turned back near the ends of the stroke (seed 22).",
            lambda: VirtualServo(seed=22).random_steps_experiment(40.0)),
    Dataset("servo/identification.csv",
            "The same servo, 40 s of random command steps 1.2-3.5 V that change direction only near the ends of "
            "the stroke, so that the carriage keeps moving: an input for the gray-box fit (seed 23).",
            lambda: VirtualServo(seed=23).random_steps_experiment(40.0, low_V=1.2, high_V=3.5, hold_s=(0.3, 1.2),
                                                                  keep_direction=True, zero_fraction=0.0)),
    Dataset("servo/closed_loop.csv",
            "The same servo under P control, u = 0.3 V/mm (r - x), to set points 3-15 mm apart held 1-3 s (seed 24).",
            lambda: VirtualServo(seed=24).setpoint_experiment(40.0)),
    Dataset("servo/clean.csv",
            "A servo without friction (no dead zone), otherwise as above, random command steps: a record on which "
            "the diagnosis must find nothing (seed 25).",
            lambda: VirtualServo(hardware=ServoHardware.design(dead_zone_V=0.0), seed=25).random_steps_experiment(40.0)),
    Dataset("servo/velocity_saturation.csv",
            "A servo without friction whose supply limits the speed to 25 mm/s; random command steps up to 6 V "
            "(seed 26).",
            lambda: VirtualServo(hardware=ServoHardware.design(dead_zone_V=0.0, velocity_limit_mm_per_s=25.0),
                                 seed=26).random_steps_experiment(40.0, high_V=6.0)),
    Dataset("servo/backlash.csv",
            "A servo without friction with 1 mm of play between screw and carriage (60 mm/s limit); random command "
            "steps (seed 27).",
            lambda: VirtualServo(hardware=ServoHardware.design(dead_zone_V=0.0, backlash_mm=1.0,
                                                               velocity_limit_mm_per_s=60.0),
                                 seed=27).random_steps_experiment(40.0)),
    Dataset("servo/time_delay.csv",
            "A servo without friction whose command arrives 60 ms late (60 mm/s limit), under P control with "
            "K_c = 0.5 V/mm (seed 28).",
            lambda: VirtualServo(hardware=ServoHardware.design(dead_zone_V=0.0, delay_s=0.06,
                                                               velocity_limit_mm_per_s=60.0),
                                 seed=28).setpoint_experiment(40.0, gain_V_per_mm=0.5)),
    Dataset("servo/asymmetric_gain.csv",
            "A servo without friction whose gain for negative commands is 0.8 of that for positive ones (60 mm/s "
            "limit); random command steps (seed 29).",
            lambda: VirtualServo(hardware=ServoHardware.design(dead_zone_V=0.0, negative_gain_ratio=0.8,
                                                               velocity_limit_mm_per_s=60.0),
                                 seed=29).random_steps_experiment(40.0)),
    Dataset("platform/friction_x.csv",
            "Paper Figs. 5-6: constant-velocity tests on the virtual x axis (two-inertia axis with its belt, "
            "direction-dependent Stribeck friction of parameters.AXES['x'], guides and screw misaligned so that the "
            f"friction grows by {100 * FRICTION_X_RIG.misalignment.gain:g} % per stroke away from "
            f"x = {1e3 * FRICTION_X_RIG.misalignment.aligned_at_m:g} mm, "
            f"{100 * FRICTION_X_RIG.run_to_run:g} % run-to-run scatter, cogging and ripple, "
            "a PI speed loop on the 10000-count motor encoder at 1 kHz): mean encoder speed and mean torque "
            "reading over whole ripple periods centred on the stroke, speeds +-0.5..150 rad/s, each twice (seed 31).",
            lambda: FRICTION_X_RIG.constant_velocity_test(repeats=2, title="constant-velocity tests, x axis")),
    Dataset("platform/friction_clean.csv",
            "The same tests on an x axis with guides and screw in line and symmetric Coulomb + viscous friction "
            f"(Tc = {FRICTION_CLEAN_RIG.friction_law.Tc_pos_Nm:.4g} N m, c = {FRICTION_CLEAN_RIG.friction_law.c_pos_Nms:.3g} "
            "N m s, no Stribeck hump): a record on which the diagnosis must find nothing (seed 32).",
            lambda: FRICTION_CLEAN_RIG.constant_velocity_test(
                repeats=2, title="constant-velocity tests, aligned axis with Coulomb + viscous friction")),
    Dataset("platform/friction_offset.csv",
            f"The aligned Coulomb + viscous axis again, its drive reading the current "
            f"{FRICTION_OFFSET_RIG.torque_offset_Nm:g} N m high (an offset of "
            f"{100 * FRICTION_OFFSET_RIG.torque_offset_Nm / FRICTION_OFFSET_RIG.axis.torque_max_Nm:.2g} % of full "
            "scale): a pure torque offset (seed 33).",
            lambda: FRICTION_OFFSET_RIG.constant_velocity_test(
                repeats=2, title="constant-velocity tests, a drive with a current-sensor offset")),
    Dataset("platform/isolation_clean.csv",
            "Paper test 4 on the virtual y axis under the paper's design (regulator (12), notch, position loop, 1 kHz, "
            "one sample of latency): both accelerometers (0.2 Hz AC coupling, 60 Hz anti-alias, 16 bits) over a "
            "3-10 Hz sweep of 6 m/s^2 in 7.5 s, the axis's friction reduced to the viscous part the design "
            "compensates, a 0.5 mN m torque ripple: a record on which the diagnosis must find nothing (seed 41).",
            lambda: _isolation_record("y sweep 3-10 Hz at 6 m/s^2 under the paper's design", 41)),
    Dataset("platform/isolation_filter.csv",
            "The same test with an extra 2nd-order Butterworth low-pass at 25 Hz in the top accelerometer's "
            "conditioning, which the loop feeds back (seed 42).",
            lambda: _isolation_record("the same sweep, an extra 25 Hz low-pass on the top channel", 42,
                                      sensor_filter_Hz=25.0)),
    Dataset("platform/isolation_saturation.csv",
            "The same test with the drive's torque limited to 0.045 N m, 60 % of the peak the loop asks for (seed 43).",
            lambda: _isolation_record("the same sweep, the torque limited to 0.045 N m", 43, torque_limit_Nm=0.045)),
    Dataset("platform/isolation_delay.csv",
            "A 3-40 Hz sweep of 6 m/s^2 (the loop's phase runs out above the isolation band) with 0.25 ms of "
            "latency beyond the design's one sample; half a millisecond more would make the loop unstable (seed 44).",
            lambda: _isolation_record("y sweep 3-40 Hz, 0.25 ms of extra latency", 44, f1_Hz=40.0,
                                      extra_delay_s=0.25e-3)),
    Dataset("platform/isolation_resonance.csv",
            "A 3-50 Hz sweep of 6 m/s^2 with the top accelerometer on a mode at 130 Hz, damping ratio 0.05 (a "
            "flexible upper base); any such mode below about 110 Hz would make the paper's loop unstable (seed 45).",
            lambda: _isolation_record("y sweep 3-50 Hz, the top accelerometer on a 130 Hz mode", 45, f1_Hz=50.0,
                                      resonance_Hz=130.0, resonance_zeta=0.05)),
    Dataset("platform/isolation_friction.csv",
            "The paper's test 4 as the campaign runs it (`rigtools.virtual_rig.campaign.run_test(4)`): a 3-10 Hz sweep "
            "of 6 m/s^2 over 14 s on the y axis with its full direction-dependent Stribeck friction (Karnopp "
            "stick-slip) and the book's compensation of it (the identified curve on the encoder speed filtered at "
            "10 Hz, nothing below 0.5 rad/s, where it reads the set-point's speed), 15 s recorded (seed 46).",
            lambda: _isolation_friction_record(46)),
    Dataset("platform/axis_x.csv",
            "Chapter 11's identification experiment on the x axis (two inertias on its 48 Hz belt, its "
            "direction-dependent Stribeck friction, a current sensor reading 1.5 N high, 2 um encoder on the motor, "
            "PID at 1 kHz): traverses of +-40 mm at 50 mm/s with a 30 Hz broadband motion of 0.15 mm rms, 8 s "
            "(seed 61).",
            axis_x_record),
    Dataset("platform/axis_belt.csv",
            "The same experiment on the y axis (45 Hz belt, its friction, no sensor offset), the broadband motion "
            "up to 40 Hz and 0.2 mm rms (seed 62).",
            axis_belt_record),
    Dataset("platform/axis_clean.csv",
            "A rigid axis without friction (the x axis's inertia on a stiff coupling, viscous drag 133 N s/m) "
            "following a 0.3-3.1 Hz multisine of 30 mm under the same PID: a record on which the diagnosis must "
            "find nothing (seed 63).",
            axis_clean_record),
    Dataset("platform/axis_z_balance.csv",
            "The z axis on a stiff coupling with viscous drag only (133 N s/m), carried by its pneumatic balance "
            "(400 N/m), following a 0.3-3.1 Hz multisine of 30 mm under the PID (seed 64).",
            axis_z_balance_record),
    Dataset("platform/axis_stribeck.csv",
            "The x axis's inertia on a stiff coupling with a Stribeck friction (15 N sliding, 30 N at rest, "
            "falling over 12.7 mm/s), slow traverses of +-10 mm at 32 mm/s swaying by 80 % at 0.6 Hz (seed 65).",
            axis_stribeck_record),
)


def write_all(data_dir) -> list[Path]:
    """Write every record of :data:`DATASETS` under ``data_dir``; returns the paths.

    Parameters
    ----------
    data_dir : path
        The data directory.

    Returns
    -------
    list[Path]
    """
    out = []
    for ds in DATASETS:
        path = Path(data_dir) / ds.path
        path.parent.mkdir(parents=True, exist_ok=True)
        save_record(ds.make(), path)
        out.append(path)
    return out
