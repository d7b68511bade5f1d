"""The virtual rig: higher-fidelity simulators that stand in for the laboratory.

They are kept apart from the models the book teaches.  They write records in
exactly the format a real rig would (:mod:`rigtools.records`), so every routine
that reads a record cannot tell them from measurements.
"""
from rigtools.virtual_rig.shaker import Accelerometer, VirtualShaker, operating_grid

__all__ = ["Accelerometer", "VirtualShaker", "operating_grid"]
from rigtools.virtual_rig import campaign, components, datasets, frame, mount, platform, \
    platform_axis, platform_friction, servo, shaker  # noqa: F401  (the subpackage's modules, as attributes)
