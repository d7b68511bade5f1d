"""Physics: one implementation of each law of the two rigs, in SI units, without plotting.

The linkage of the shaker (:mod:`.linkage`), its accelerometer (:mod:`.accelerometer`) and
components (:mod:`.components`), the carriage servo and its non-ideal blocks (:mod:`.servo`), the
gimbal's mount (:mod:`.mount`), the platform's two-inertia axis (:mod:`.axis`), its pneumatic
balance (:mod:`.pneumatic`) and friction (:mod:`.friction`: the one Stribeck law and stick rule).
Linear parts are python-control systems, discretised by python-control or scipy.
"""
from rigtools.physics import accelerometer, axis, components, conditioning, friction, linkage, \
    loop, mount, pneumatic, servo  # noqa: F401  (the subpackage's modules, as attributes)
