"""The paper's campaign on the virtual platform (rigtools.virtual_rig.campaign): tests 1-4 and the improved
design's dwells."""
import numpy as np
import pytest

from rigtools.design.vibration import improved_design, paper_design
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.campaign import (TESTS, compensation_for, dwell_isolation, hardware_for, run_test,
                                           tone_amplitude)


def test_run_test_refuses_unknown_test():
    with pytest.raises(ValueError, match="tests 1-4"):
        run_test(5)



@pytest.fixture(scope="module")
def paper_results():
    return {n: run_test(n) for n in TESTS}



def test_paper_test3_reproduces_four_times(paper_results):
    assert abs(paper_results[3].isolation - 4.0) < 0.4



def test_paper_test4_about_three_at_10Hz(paper_results):
    f, ratio = paper_results[4].sweep
    at10 = ratio[np.argmin(np.abs(f - 10.0))]
    assert 2.6 < at10 < 3.6
    # isolation falls with frequency across the sweep, as the paper's Fig. 19
    assert ratio[0] > ratio[-1]



def test_paper_tests_stay_in_the_actuator_limits(paper_results):
    for r in paper_results.values():
        for run in r.runs.values():
            assert not run.stroke_exceeded
            assert run.saturated_fraction == 0.0



def test_circle_followed_within_a_few_mm(paper_results):
    assert paper_results[3].circle_error_mm_rms < 4.0



def test_improved_design_isolates_ten_times_over_1_to_10Hz():
    f, ratio, travel_mm, torque = dwell_isolation(improved_design, "y")
    assert np.min(ratio) >= 10.0, np.round(ratio, 1)
    assert np.max(travel_mm) < 100.0
    assert np.max(torque) < axis("y").torque_max_Nm



def test_the_compensation_is_the_axis_law_outside_its_dead_band():
    fr = axis("y").friction
    comp = compensation_for("y")
    assert comp(0.1) == 0.0 and comp(-0.2) == 0.0
    from rigtools.physics.friction import friction_torque
    assert comp(20.0) == pytest.approx(float(friction_torque(20.0, fr)), rel=1e-9)
    assert comp(-20.0) == pytest.approx(float(friction_torque(-20.0, fr)), rel=1e-9)


def test_the_hardware_of_a_design_carries_its_conditioning():
    d = improved_design("y")
    hw = hardware_for(d)
    assert hw.axis == d.axis and hw.sensors.conditioning == d.conditioning


def test_tone_amplitude_of_a_planted_sinusoid():
    t = np.arange(3000) * 1e-3
    assert tone_amplitude(t, 0.7 * np.sin(2 * np.pi * 4 * t + 0.3) + 2.0, 4.0) == pytest.approx(0.7, rel=1e-9)
