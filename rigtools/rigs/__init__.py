"""Rig parameter sets: the sources' tables and the book's choices, each number once.

:mod:`.shaker` (thesis Tables 6.1-6.3), :mod:`.servo` (the carriage servo), :mod:`.mount`
(the gimbal's mount), :mod:`.platform` (the platform's axes, limits and balance).
"""
from rigtools.rigs import mount, platform, servo, shaker  # noqa: F401  (the subpackage's modules, as attributes)
