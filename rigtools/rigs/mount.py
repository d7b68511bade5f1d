"""The gimbal's mount as the book assumes it, and the protocol of its stepped-sine experiment.

The thesis gives no numbers for the mount: the book chooses a 20 kg gimbal on springs
tuned to 8 Hz, so that it isolates above 11 Hz, below the helicopter's vibrations up to
40 Hz (thesis Fig. 1.1), with a viscous part of zeta = 0.05 and a roll damper whose
friction is 8 N (0.4 m/s^2 per kg of payload, 0.04 g).  The experiment steps the shaker
through 3-25 Hz, dense around the resonance, at base levels of 0.025 to 0.2 g, the range
of the helicopter's vibrations, the lowest below the roll damper's friction.
"""
from __future__ import annotations

import numpy as np

from rigtools.physics.mount import RollDamperMount

__all__ = ["BOOK_MOUNT", "BOOK_LEVELS_M_PER_S2", "book_frequencies"]

#: The mount the book assumes: 8 Hz springs, zeta = 0.05, a 20 kg payload and a roll damper
#: of 0.4 m/s^2 per kg of payload (8 N).
BOOK_MOUNT = RollDamperMount(fn_Hz=8.0, zeta=0.05, mass_kg=20.0, mu_m_per_s2=0.4)

#: Base levels of the book's mount experiment, m/s^2: 0.025 to 0.2 g, the range of the
#: helicopter's vibrations (thesis Fig. 1.1), the lowest below the roll damper's friction.
BOOK_LEVELS_M_PER_S2 = (0.25, 0.5, 1.0, 2.0)


def book_frequencies():
    """The book's stepped-sine grid: 3-25 Hz, dense around the 8 Hz resonance.

    Returns
    -------
    ndarray
        23 frequencies, Hz: 3, 4, 5; 6 to 11 by 0.5; 12 to 24 by 1.5.
    """
    return np.round(np.concatenate([np.arange(3.0, 6.0, 1.0), np.arange(6.0, 11.01, 0.5),
                                    np.arange(12.0, 25.01, 1.5)]), 3)
