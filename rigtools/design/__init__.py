"""Design: the controllers and set-point rules built on the physics.

The carriage servo's observer-based state feedback (:mod:`.state_feedback`, :mod:`.sensitivity`,
:mod:`.discrete`, :mod:`.servo_loop`), the shaker's stroke set-point rule (:mod:`.stroke`) and
the platform's vibration and position loops (:mod:`.vibration`).
"""
from rigtools.design import compensation, discrete, sensitivity, servo_loop, state_feedback, \
    stroke, vibration  # noqa: F401  (the subpackage's modules, as attributes)
