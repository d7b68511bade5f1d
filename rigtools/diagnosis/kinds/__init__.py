"""The experiment kinds the diagnosis knows, by name."""
from rigtools.diagnosis.kinds.shaker_stroke import ShakerStroke
from rigtools.diagnosis.kinds.mount import Mount
from rigtools.diagnosis.kinds.shaker_frame import ShakerFrame
from rigtools.diagnosis.kinds.servo import Servo
from rigtools.diagnosis.kinds.axis_friction import AxisFriction
from rigtools.diagnosis.kinds.isolation import Isolation
from rigtools.diagnosis.kinds.axis_dynamics import AxisDynamics

KINDS = {k.name: k for k in (ShakerStroke(), Mount(), ShakerFrame(), Servo(), AxisFriction(), Isolation(), AxisDynamics(),)}

__all__ = ["KINDS", "ShakerStroke", "Mount", "ShakerFrame", "Servo", "AxisFriction", "Isolation", "AxisDynamics"]
