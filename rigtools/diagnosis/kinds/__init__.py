"""The experiment kinds the diagnosis knows, by name."""
from .shaker_stroke import ShakerStroke
from .mount import Mount
from .shaker_frame import ShakerFrame
from .servo import Servo
from .axis_friction import AxisFriction

KINDS = {k.name: k for k in (ShakerStroke(), Mount(), ShakerFrame(), Servo(), AxisFriction(),)}

__all__ = ["KINDS", "ShakerStroke", "Mount", "ShakerFrame", "Servo", "AxisFriction"]
