"""The experiment kinds the diagnosis knows, by name."""
from .shaker_stroke import ShakerStroke
from .mount import Mount
from .shaker_frame import ShakerFrame
from .servo import Servo
from .axis_friction import AxisFriction
from .isolation import Isolation
from .axis_dynamics import AxisDynamics

KINDS = {k.name: k for k in (ShakerStroke(), Mount(), ShakerFrame(), Servo(), AxisFriction(), Isolation(), AxisDynamics(),)}

__all__ = ["KINDS", "ShakerStroke", "Mount", "ShakerFrame", "Servo", "AxisFriction", "Isolation", "AxisDynamics"]
