"""The experiment kinds of a record (DESIGN section 5), as data.

Each kind fixes the columns a record of that kind must hold (name and unit),
whether it is a uniformly sampled time series, and how many rows it needs at
least for its nominal model to be identified.  :mod:`rigtools.records`
validates records against this table; the diagnosis attaches its models and
causes to the same kind names.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass

__all__ = [
    "ExperimentSpec",
    "EXPERIMENTS",
    "UnknownExperimentError",
    "get_experiment",
    "known_experiments",
]


@dataclass(frozen=True)
class ExperimentSpec:
    """One experiment kind.

    Parameters
    ----------
    name : str
        Kind name, the value of the ``experiment`` metadata key.
    columns : tuple of (str, str)
        Required columns as ``(name, unit)``, in the canonical order.
    time_series : bool
        True when the record is a uniformly sampled time series with a
        ``time [s]`` column.
    min_rows : int
        Fewest data rows a record of this kind may have.
    description : str
        One sentence on what the record holds.
    """

    name: str
    columns: tuple[tuple[str, str], ...]
    time_series: bool
    min_rows: int
    description: str

    @property
    def names(self) -> tuple[str, ...]:
        """Column names in canonical order."""
        return tuple(name for name, _ in self.columns)

    @property
    def units(self) -> dict[str, str]:
        """Mapping of column name to its required unit."""
        return dict(self.columns)

    @property
    def header(self) -> str:
        """The canonical header line, e.g. ``time [s],u [V],x [mm]``."""
        return ",".join(f"{name} [{unit}]" for name, unit in self.columns)

    @property
    def time_column(self) -> str | None:
        """Name of the time column (``"time"``) for time series, else None."""
        return "time" if self.time_series else None


def _spec(name, columns, time_series, min_rows, description):
    return ExperimentSpec(name, tuple(columns), time_series, min_rows, description)


EXPERIMENTS: dict[str, ExperimentSpec] = {
    spec.name: spec
    for spec in (
        _spec(
            "shaker-stroke",
            [("x", "mm"), ("omega", "rad/s"), ("a", "m/s^2")],
            False,
            8,
            "Peak acceleration at the fundamental against actuator position "
            "and shaft speed; one row per operating point.",
        ),
        _spec(
            "shaker-frame",
            [("time", "s"), ("a", "m/s^2")],
            True,
            64,
            "Acceleration of the shaker frame sampled at one operating point.",
        ),
        _spec(
            "servo",
            [("time", "s"), ("u", "V"), ("x", "mm")],
            True,
            50,
            "Carriage servo: input voltage and actuator position over time.",
        ),
        _spec(
            "mount",
            [("f", "Hz"), ("base", "m/s^2"), ("top", "m/s^2")],
            False,
            8,
            "Linear mount: base and top acceleration amplitudes against "
            "excitation frequency, at several base levels.",
        ),
        _spec(
            "potentiometer",
            [("y_s", "V"), ("x_s", "mm")],
            False,
            4,
            "Calibration of the actuator's potentiometer: voltage against the "
            "stroke measured with a ruler (thesis 6.2). No diagnosis catalogue.",
        ),
        _spec(
            "inverter",
            [("u_omega", "V"), ("omega", "rad/s")],
            False,
            4,
            "Frame frequency against the frequency inverter's control signal, "
            "the frequency estimated from the frame accelerometer (thesis 6.3). "
            "No diagnosis catalogue.",
        ),
        _spec(
            "axis-friction",
            [("v", "rad/s"), ("T", "N m")],
            False,
            8,
            "Platform axis: steady motor torque at constant speed.",
        ),
        _spec(
            "axis-dynamics",
            [("time", "s"), ("force", "N"), ("position", "m")],
            True,
            200,
            "Platform axis: applied force and measured position over time.",
        ),
        _spec(
            "isolation",
            [("time", "s"), ("base", "m/s^2"), ("top", "m/s^2")],
            True,
            200,
            "Platform in closed loop: base and upper-base acceleration over time.",
        ),
    )
}


class UnknownExperimentError(KeyError, ValueError):
    """An experiment kind that is not in :data:`EXPERIMENTS` (a KeyError and a ValueError).

    Parameters
    ----------
    message : str
        What was asked for, the closest known name and the known kinds.
    """

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


def known_experiments() -> list[str]:
    """The known experiment kind names.

    Returns
    -------
    list of str
        Sorted.
    """
    return sorted(EXPERIMENTS)


def get_experiment(name: str) -> ExperimentSpec:
    """The spec of experiment kind `name`.

    Parameters
    ----------
    name : str
        An experiment kind (``"mount"``).

    Returns
    -------
    ExperimentSpec

    Raises
    ------
    UnknownExperimentError
        (a KeyError and a ValueError) naming the known kinds.
    """
    try:
        return EXPERIMENTS[name]
    except (KeyError, TypeError):
        pass
    message = f"unknown experiment {name!r}"
    if isinstance(name, str):
        close = difflib.get_close_matches(name, EXPERIMENTS, n=1)
        if close:
            message += f" (did you mean {close[0]!r}?)"
    message += "; known kinds: " + ", ".join(known_experiments())
    raise UnknownExperimentError(message)
