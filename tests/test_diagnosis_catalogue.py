"""Cause declarations: names, parameter counts, negligible effects, evidence sentences; the Context."""
import math

import numpy as np
import pytest

from rigtools.diagnosis.catalogue import Cause, Context, evidence_fields
from rigtools.diagnosis.kinds import KINDS
from rigtools.identification.search import Parameter

LOWPASS = Cause("accelerometer-lowpass",
                (Parameter("fc_Hz", 1.0, 1e5, log=True, no_effect=math.inf, negligible=(1e4, math.inf)),),
                "a low-pass between frame and reading",
                "a first-order low-pass at {fc_Hz:.1f} Hz cuts the held-out rms error by {reduction_pct:.0f} % "
                "(p = {p_value:.1g}); a cubic in omega explained {r2[omega]:.0f} % of the residual")


def test_names_space_and_dof():
    assert LOWPASS.names == ("fc_Hz",)
    assert LOWPASS.extra_parameters == 1
    play = Cause("backlash", (Parameter("width_mm", 0.0, 5.0),), "play",
                 nuisance=(Parameter("play_position", -1.0, 1.0),))
    assert play.extra_parameters == 2 and play.space.names == ("width_mm", "play_position")
    assert Cause("x", (Parameter("a", 0.0, 1.0),), "x", dof=3).extra_parameters == 3


def test_negligible_and_sentence():
    assert LOWPASS.is_negligible({"fc_Hz": 3e4}) and not LOWPASS.is_negligible({"fc_Hz": 40.0})
    structures = [type("S", (), {"regressor": "omega", "r_squared": 0.42})()]
    fields = evidence_fields({"fc_Hz": 41.26}, 0.63, 2e-9, structures)
    assert LOWPASS.sentence(fields) == ("a first-order low-pass at 41.3 Hz cuts the held-out rms error by 63 % "
                                        "(p = 2e-09); a cubic in omega explained 42 % of the residual")
    plain = Cause("time-delay", (Parameter("delay_s", 0.0, 0.1),), "a delay")
    assert plain.sentence(evidence_fields({"delay_s": 0.0123}, 0.2, 1e-5)) == (
        "a delay: with delay_s = 0.0123 the held-out rms error falls by 20 % (one-sided p = 1e-05).")


def test_context_keeps_the_record_and_gives_a_subset_its_own_memo():
    ctx = Context({"y": np.arange(4.0)}, record="R")
    ctx.memo["column"] = 1
    sub = ctx.subset({"y": np.arange(2.0)})
    assert sub.record == "R" and sub.memo == {} and ctx.memo == {"column": 1}


def test_every_kind_declares_its_contract_causes():
    # DESIGN section 5: the contract's cause ids and parameter names
    contract = {
        "shaker-stroke": {"mounting-offset": ("h_mm", "b_mm"), "accelerometer-lowpass": ("fc_Hz",)},
        "servo": {"dead-zone": ("u0_V",), "velocity-saturation": ("vmax_mm_per_s",), "backlash": ("width_mm",),
                  "time-delay": ("delay_s",), "asymmetric-gain": ("k_neg_ratio",)},
        "mount": {"friction-damping": ("mu_m_per_s2",), "stiffening-spring": ("k3_per_m2s2",),
                  "second-mode": ("f2_Hz",)},
        "axis-friction": {"stribeck": ("Ts_Nm", "vs_rad_per_s"), "torque-offset": ("T0_Nm",)},
        "axis-dynamics": {"coulomb": ("Fc_N",), "force-offset": ("F0_N",), "stribeck": ("Fs_N", "vs_m_per_s"),
                          "spring": ("k_N_per_m",), "belt-resonance": ("f_Hz",)},
        "isolation": {"resonance": ("f_Hz", "zeta"), "time-delay": ("delay_s",), "sensor-filter": ("fc_Hz",)},
    }
    for kind, causes in contract.items():
        declared = KINDS[kind].causes
        for cause, params in causes.items():
            assert cause in declared, (kind, cause)
            assert set(params) <= set(declared[cause].names), (kind, cause, declared[cause].names)
