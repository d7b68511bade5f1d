"""The sampled digital loop (rigtools.physics.loop) as the design builds it (rigtools.design.vibration.digital_loop):
the design model in the isolation band, the sensor chain, the modal simulation against the plain recursion, the
clip, the friction hook against the stick rule written out, and the base reconstruction."""
import math

import control as ct
import numpy as np
import pytest
from scipy import signal

from rigtools.design.vibration import closed_loop, digital_loop, paper_design
from rigtools.physics.conditioning import conditioning
from rigtools.physics.loop import LoopCauses, base_acceleration, hold_integrals

TAU = 2 * math.pi
DT = 1e-3


@pytest.fixture(scope="module")
def loop():
    return digital_loop(paper_design("y"), DT)


def _response(loop, g, causes, f_Hz):
    """Top reading over base acceleration of the sampled loop at f_Hz (the base reading's
    feedforward path is empty in the paper's design)."""
    A, B0, B1, Bb, Bw, C, Db = loop.matrices(g, causes)
    z = np.exp(1j * TAU * f_Hz * DT)
    return complex(C[0] @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B0 + z * B1))


def test_sampled_loop_is_the_design_model_in_the_isolation_band(loop):
    # the reading is H_c a_top; the design model (continuous, no latency) a_top / a_b
    d = paper_design("y")
    T = closed_loop(d)[0, 0]
    H = conditioning(d.conditioning)
    for f in (1.0, 2.0, 5.0, 10.0):
        design = complex(ct.evalfr(T, 1j * TAU * f)) * complex(ct.evalfr(H, 1j * TAU * f))
        sampled = _response(loop, 1.0, LoopCauses(), f)
        assert abs(sampled / design - 1) < 0.02 * max(1.0, f / 5), f
    # isolation: the paper's design attenuates the 5 Hz base acceleration by more than 4
    assert abs(_response(loop, 1.0, LoopCauses(), 5.0)) < 0.25



def test_a_sensor_filter_is_its_butterworth_in_the_reading(loop):
    # with the loop gain at zero the reading's extra filter is the only change
    for f in (5.0, 20.0, 40.0):
        ratio = _response(loop, 1e-9, LoopCauses(fc_Hz=30.0), f) / _response(loop, 1e-9, LoopCauses(), f)
        w = TAU * 30.0
        s = 1j * TAU * f
        assert ratio == pytest.approx(w * w / (s * s + math.sqrt(2) * w * s + w * w), rel=2e-3)



def test_modal_simulation_is_the_plain_recursion(loop):
    rng = np.random.default_rng(1)
    n = 3000
    a = signal.lfilter(*signal.butter(2, 0.04), rng.standard_normal(n)) * 20
    b = a + 0.01 * rng.standard_normal(n)
    for g, causes in ((1.0, LoopCauses()), (0.9, LoopCauses(f_Hz=140.0, zeta=0.05, delay_s=0.33e-3)),
                      (1.0, LoopCauses(fc_Hz=25.0, limit_Nm=0.02))):
        A, B0, B1, Bb, Bw, C, Db = loop.matrices(g, causes)
        a_next = np.r_[a[1:], a[-1]]
        x = np.zeros(A.shape[0])
        ref = np.zeros((3, n))
        for k in range(n):
            out = C @ x + Db * b[k]
            w = 0.0 if causes.limit_Nm is None else float(np.clip(out[1], -causes.limit_Nm, causes.limit_Nm) - out[1])
            ref[:, k] = out
            x = A @ x + B0 * a[k] + B1 * a_next[k] + Bb * b[k] + Bw * w
        sim = loop.simulate(a, b, g, causes)
        err = np.max(np.abs(sim - ref), axis=1) / np.max(np.abs(ref), axis=1)
        assert np.all(err < 1e-7), err
    # the limit clipped a good share of the command, so the test saw the saturation
    assert np.mean(np.abs(ref[1]) > 0.02) > 0.05



def test_a_limit_above_the_peak_command_changes_nothing(loop):
    t = np.arange(4000) * DT
    a = 4.0 * np.sin(TAU * 5 * t) * np.clip(t / 0.5, 0, 1)
    lin = loop.simulate(a, a)
    peak = np.max(np.abs(lin[1]))
    assert np.array_equal(loop.simulate(a, a, causes=LoopCauses(limit_Nm=1.01 * peak)), lin)
    clipped = loop.simulate(a, a, causes=LoopCauses(limit_Nm=0.5 * peak))
    assert np.max(np.abs(clipped[0] - lin[0])) > 0.05 * np.max(np.abs(lin[0]))



def test_base_acceleration_undoes_the_conditioning():
    cond = paper_design("y").conditioning
    fine = 20
    t = np.arange(6000 * fine) * (DT / fine)
    for f in (3.0, 10.0, 30.0):
        a = np.sin(TAU * f * t) * np.clip(t / 0.5, 0, 1)
        Hd = ct.c2d(ct.ss(conditioning(cond)), DT / fine, method="tustin")
        reading = np.asarray(ct.forced_response(Hd, U=a).outputs).ravel()[::fine]
        back = base_acceleration(reading, DT, cond)
        truth = a[::fine]
        late = slice(3000, 5990)
        err = np.std(back[late] - truth[late]) / np.std(truth[late])
        assert err < 0.001 + 0.004 * (f / 30) ** 2, (f, err)



def _reference_friction(loop, a, b, g, causes):
    """The friction rule of IsolationLoop._friction, written out on the full state, one sample at a
    time (no modes, no windows)."""
    s = loop.sampled(g, causes)
    r = loop.r_m_per_rad
    tc, tk, band = causes.friction_Nm, causes.compensation_Nm, 0.5
    a_next = np.r_[a[1:], a[-1]]
    x = np.zeros(s.A.shape[0])
    out = np.zeros((4, a.size))
    gain = float(s.C[2] @ s.Bf) / r
    stuck = True
    for k in range(a.size):
        o = s.C @ x + s.Db * b[k]
        out[:, k] = o
        if k == a.size - 1:
            break
        w = tk * float(np.clip(o[3] / band, -1, 1))
        free = s.A @ x + s.B0 * a[k] + s.B1 * a_next[k] + s.Bb * b[k] + s.Bw * w
        v = 0.0 if stuck else o[2] / r
        drive = (s.C[2] @ free / r - v) / gain
        if stuck:
            f = -drive if abs(drive) <= tc else -math.copysign(tc, drive)
            stuck = abs(drive) <= tc
        else:
            sg = math.copysign(1.0, v)
            if sg * (v + gain * (drive - sg * tc)) > 0:
                f = -sg * tc
            else:
                alpha = v / (-gain * (drive - sg * tc))
                stuck = abs(drive) <= tc
                f = -alpha * sg * tc - (1 - alpha) * drive if stuck else sg * tc * (1 - 2 * alpha)
        x = free + s.Bf * f
    return out[:3]



def test_the_friction_loop_is_the_plain_recursion(loop):
    # the modes jumped between reversals give the sample-by-sample rule on the full state
    rng = np.random.default_rng(4)
    n = 3000
    a = signal.lfilter(*signal.butter(2, 0.03), rng.standard_normal(n)) * 25
    b = a + 0.01 * rng.standard_normal(n)
    for g, causes in ((1.0, LoopCauses(friction_Nm=0.06, compensation_Nm=0.055, viscous_share=0.9)),
                      (0.9, LoopCauses(friction_Nm=0.03, fc_Hz=40.0)),
                      (1.0, LoopCauses(friction_Nm=0.05, compensation_Nm=0.05, limit_Nm=0.12))):
        ref = _reference_friction(loop, a, b, g, causes) if causes.limit_Nm is None else None
        sim, f, w = loop.simulate(a, b, g, causes, with_torques=True)
        if ref is not None:
            err = np.max(np.abs(sim - ref), axis=1) / np.max(np.abs(ref), axis=1)
            assert np.all(err < 1e-8), err
        # the friction is -Tc sign(v) over a sample the screw slides through, at most Tc where it
        # holds the screw, and the screw did stick
        v = sim[2]
        moving = np.abs(v) > 1e-9 * np.max(np.abs(v))
        through = moving[:-1] & moving[1:] & (v[:-1] * v[1:] > 0)
        assert np.allclose(f[:-1][through], -causes.friction_Nm * np.sign(v[:-1][through]), rtol=0, atol=1e-12)
        assert np.max(np.abs(f)) <= causes.friction_Nm + 1e-12
        assert np.mean(np.abs(v) < 1e-9 * np.max(np.abs(v))) > 0.01
        # held torques reproduce the stepped loop (the linear loop with the friction as its input)
        held = loop.simulate(a, b, g, causes, torques=(f, w))
        assert np.max(np.abs(held - sim)) < 1e-9 * np.max(np.abs(sim))



def test_a_screw_the_friction_holds_carries_the_upper_base_with_the_lower(loop):
    # a Coulomb torque no drive breaks: the screw never turns at a sample, the top reads the base's
    # acceleration (to what the belt and the friction held over a sample let it move within one)
    t = np.arange(3000) * DT
    a = 1.0 * np.sin(TAU * 4 * t) * np.clip(t / 0.5, 0, 1)
    sim = loop.simulate(a, a, 1.0, LoopCauses(friction_Nm=5.0))
    assert np.max(np.abs(sim[2])) < 1e-12
    reading = ct.c2d(ct.ss(conditioning(paper_design("y").conditioning)), DT, method="foh")
    expected = np.asarray(ct.forced_response(reading, U=a).outputs).ravel()
    assert np.max(np.abs(sim[0] - expected)) < 1e-3 * np.max(np.abs(expected))



def test_hold_integrals_are_the_exact_sampling():
    # a first-order lag x' = -a x + a u over h: e^{-ah}, 1 - e^{-ah}, and the ramp's share
    a, h = 50.0, 1e-3
    Phi, full, ramp = hold_integrals(np.array([[-a]]), np.array([[a]]), h)
    e = math.exp(-a * h)
    assert Phi[0, 0] == pytest.approx(e, rel=1e-14)
    assert full[0, 0] == pytest.approx(1 - e, rel=1e-12)
    # int_0^h e^{-as} (h - s)/h ds a = 1 - (1 - e^{-ah}) / (a h)
    assert ramp[0, 0] == pytest.approx(1 - (1 - e) / (a * h), rel=1e-10)
