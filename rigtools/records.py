"""Records: one measurement as one CSV file (DESIGN section 4).

A record is UTF-8 text.  Leading lines beginning with ``#`` are metadata,
``# key: value``; the key ``experiment`` is required and names the
experiment kind (:mod:`rigtools.experiments`).  Then one header line of
comma-separated ``name [unit]``, then numeric rows::

    # experiment: servo
    # title: carriage servo, 2 V steps
    # sample_rate_hz: 100
    time [s],u [V],x [mm]
    0.0,0.0,50.02

Loading validates and refuses with a :class:`RecordError` whose message is one
line, ``<file>: line <n>: <fault>``.  Nothing is silently dropped or
resampled.  :func:`format_record` writes every value in the shortest form
that reads back to the same float64, so saving and loading round-trip bit
for bit.
"""
from __future__ import annotations

import difflib
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from rigtools.experiments import EXPERIMENTS, ExperimentSpec, known_experiments

__all__ = [
    "RecordError",
    "Record",
    "parse_record",
    "load_record",
    "format_record",
    "save_record",
    "make_record",
    "validate_file",
]

#: Largest relative departure of a time step (or of ``sample_rate_hz``) from
#: the median step before a record counts as not uniformly sampled.
UNIFORM_TOLERANCE = 0.01

_KEY = r"[A-Za-z_][A-Za-z0-9_.\-]*"
_META_RE = re.compile(rf"^#\s*(?P<key>{_KEY})\s*:\s*(?P<value>.*?)\s*$")
_KEY_RE = re.compile(rf"^{_KEY}$")
_HEADER_RE = re.compile(r"^(?P<name>[^\[\],]*?)\s*\[(?P<unit>[^\[\],]*)\]$")
_NUMBER_RE = re.compile(r"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")


def _q(text: str, limit: int = 60) -> str:
    """Quote user text for a one-line message (escaped, shortened)."""
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return repr(text)


class RecordError(ValueError):
    """A record that breaks the contract.

    ``str(error)`` is one line, ``"<file>: line <n>: <fault>"``, or
    ``"<file>: <fault>"`` when no single line is at fault.

    Attributes
    ----------
    path : str
        The file (or the source name given to :func:`parse_record`).
    line : int or None
        1-based line number of the fault, if one applies.
    fault : str
        What is wrong.
    """

    def __init__(self, path, line: int | None, fault: str):
        self.path = str(path)
        self.line = None if line is None else int(line)
        self.fault = " ".join(str(fault).split())  # always one line
        if self.line is None:
            message = f"{self.path}: {self.fault}"
        else:
            message = f"{self.path}: line {self.line}: {self.fault}"
        super().__init__(message)

    def __reduce__(self):
        return (type(self), (self.path, self.line, self.fault))


def _check_metadata_entry(key, value):
    """Return a fault string if ``key: value`` cannot be written and read back."""
    if not isinstance(key, str) or not _KEY_RE.match(key):
        return f"metadata key {key!r} is not a name (letters, digits, '_', '.', '-')"
    if not isinstance(value, str):
        return f"metadata value of {key!r} is not a string: {value!r}"
    if value != value.strip() or not value or any(c in value for c in "\r\n"):
        return (f"metadata value of {key!r} must be non-empty, on one line and "
                f"without surrounding whitespace: {value!r}")
    return None


@dataclass(frozen=True, eq=False)
class Record:
    """One validated measurement.

    Parameters
    ----------
    experiment : str
        Experiment kind, equal to ``metadata["experiment"]``.
    metadata : dict of str to str
        All ``# key: value`` lines in file order, ``experiment`` included.
    names, units : tuple of str
        Column names and units in file order.
    data : ndarray, shape (n_rows, n_cols), float64
        The values; stored read-only.
    path : str or None
        The file the record was loaded from, if any.

    Notes
    -----
    The constructor checks only the structure.  Build records with
    :func:`make_record`, :func:`parse_record` or :func:`load_record`, which
    validate against the experiment kind.  Equality compares experiment,
    metadata, columns and the bits of the data (not ``path``).
    """

    experiment: str
    metadata: dict[str, str]
    names: tuple[str, ...]
    units: tuple[str, ...]
    data: np.ndarray
    path: str | None = field(default=None)

    def __post_init__(self):
        metadata = dict(self.metadata)
        for key, value in metadata.items():
            fault = _check_metadata_entry(key, value)
            if fault:
                raise ValueError(fault)
        if metadata.get("experiment") != self.experiment:
            raise ValueError(
                f"metadata['experiment'] is {metadata.get('experiment')!r}, "
                f"expected {self.experiment!r}")
        names, units = tuple(self.names), tuple(self.units)
        data = np.array(self.data, dtype=np.float64, copy=True)
        if data.ndim != 2 or data.shape[1] != len(names) or len(units) != len(names):
            raise ValueError(
                f"data of shape {data.shape} does not match {len(names)} names "
                f"and {len(units)} units")
        data.setflags(write=False)
        object.__setattr__(self, "metadata", metadata)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "data", data)
        if self.path is not None:
            object.__setattr__(self, "path", os.fspath(self.path))

    def __getitem__(self, name: str) -> np.ndarray:
        """Column `name` (without its unit) as a read-only 1-D array."""
        try:
            index = self.names.index(name)
        except ValueError:
            raise KeyError(
                f"no column {name!r} in this {self.experiment} record; "
                f"available: {', '.join(self.names)}") from None
        return self.data[:, index]

    def __len__(self) -> int:
        return self.data.shape[0]

    def __eq__(self, other):
        if not isinstance(other, Record):
            return NotImplemented
        return (self.experiment == other.experiment
                and list(self.metadata.items()) == list(other.metadata.items())
                and self.names == other.names and self.units == other.units
                and self.data.shape == other.data.shape
                and self.data.tobytes() == other.data.tobytes())

    __hash__ = None

    @property
    def spec(self) -> ExperimentSpec:
        """The :class:`~rigtools.experiments.ExperimentSpec` of the kind."""
        return EXPERIMENTS[self.experiment]

    @property
    def columns(self) -> list[str]:
        """Column labels ``"name [unit]"`` in file order."""
        return [f"{n} [{u}]" for n, u in zip(self.names, self.units)]

    def unit(self, name: str) -> str:
        """Unit of column `name`."""
        self[name]  # KeyError with the available names
        return self.units[self.names.index(name)]

    @property
    def sample_rate_hz(self) -> float:
        """Sample rate in Hz: ``metadata["sample_rate_hz"]`` or 1 / median step.

        Raises
        ------
        ValueError
            If the kind is not a time series.
        """
        if not self.spec.time_series:
            raise ValueError(f"a {self.experiment} record is not a time series")
        if "sample_rate_hz" in self.metadata:
            return float(self.metadata["sample_rate_hz"])
        return float(1.0 / np.median(np.diff(self["time"])))


# --------------------------------------------------------------------------
# validation shared by text and arrays


class _Where:
    """Line numbers of a parsed file, or row wording for in-memory records."""

    def __init__(self, meta_lines=None, header_line=None, first_row_line=None):
        self.meta_lines = meta_lines or {}
        self.header_line = header_line
        self.first_row_line = first_row_line

    def meta(self, key):
        return self.meta_lines.get(key)

    def row(self, index):
        """(line, suffix) for data row `index` (0-based)."""
        if self.first_row_line is None:
            return None, f" (row index {index})"
        return self.first_row_line + index, ""


def _validate_columns(source, spec, names, units, where):
    """Check column names and units against the kind."""
    line = where.header_line
    seen = set()
    for name in names:
        if name in seen:
            raise RecordError(source, line, f"duplicate column {name!r}")
        seen.add(name)
    required = spec.units
    missing = [f"{n} [{u}]" for n, u in spec.columns if n not in seen]
    extra = [f"{n} [{u}]" for n, u in zip(names, units) if n not in required]
    parts = []
    if missing:
        parts.append("missing required column(s) " + ", ".join(map(repr, missing)))
    if extra:
        parts.append("extra column(s) " + ", ".join(map(repr, extra)))
    if parts:
        raise RecordError(
            source, line,
            "; ".join(parts) + f" for experiment {spec.name!r} (expected {spec.header!r})")
    for name, unit in zip(names, units):
        if unit != required[name]:
            raise RecordError(
                source, line,
                f"wrong unit for column {name!r}: expected [{required[name]}], "
                f"found [{unit}]")


def _validate_data(source, spec, metadata, names, data, where):
    """Check values, time axis, sample rate and row count."""
    if data.size and not np.all(np.isfinite(data)):
        row, col = np.argwhere(~np.isfinite(data))[0]
        line, suffix = where.row(int(row))
        raise RecordError(
            source, line,
            f"non-finite value {float(data[row, col])!r} in column {names[col]!r}{suffix}")
    n = data.shape[0]
    step = None
    if spec.time_series and n >= 2:
        t = data[:, names.index("time")]
        dt = np.diff(t)
        bad = np.flatnonzero(dt <= 0)
        if bad.size:
            k = int(bad[0]) + 1
            line, suffix = where.row(k)
            prev_line, _ = where.row(k - 1)
            after = f" at line {prev_line}" if prev_line is not None else ""
            raise RecordError(
                source, line,
                f"time not strictly increasing: {float(t[k])!r} s follows "
                f"{float(t[k - 1])!r} s{after}{suffix}")
        step = float(np.median(dt))
        off = np.abs(dt - step) > UNIFORM_TOLERANCE * step
        if np.any(off):
            k = int(np.flatnonzero(off)[0]) + 1
            line, suffix = where.row(k)
            raise RecordError(
                source, line,
                f"time not uniformly sampled: step {dt[k - 1]:.6g} s departs from "
                f"the median step {step:.6g} s by "
                f"{abs(dt[k - 1] / step - 1) * 100:.3g} % (more than "
                f"{UNIFORM_TOLERANCE * 100:g} %){suffix}")
    if "sample_rate_hz" in metadata:
        text = metadata["sample_rate_hz"]
        line = where.meta("sample_rate_hz")
        fs = float(text) if _NUMBER_RE.match(text) else math.nan
        if not (math.isfinite(fs) and fs > 0):
            raise RecordError(
                source, line, f"sample_rate_hz {text!r} is not a positive number")
        if step is not None and abs(fs * step - 1.0) > UNIFORM_TOLERANCE:
            raise RecordError(
                source, line,
                f"sample_rate_hz {text} disagrees with the time column "
                f"(median step {step:.6g} s, i.e. {1.0 / step:.6g} Hz) by more than "
                f"{UNIFORM_TOLERANCE * 100:g} %")
    if n < spec.min_rows:
        raise RecordError(
            source, None,
            f"too few rows: {n} data row(s), experiment {spec.name!r} needs at "
            f"least {spec.min_rows}")


def _spec_for(source, experiment, line):
    if experiment in EXPERIMENTS:
        return EXPERIMENTS[experiment]
    hint = ""
    close = difflib.get_close_matches(str(experiment), EXPERIMENTS, n=1)
    if close:
        hint = f" (did you mean {close[0]!r}?)"
    raise RecordError(
        source, line,
        f"unknown experiment {experiment!r}{hint}; known kinds: "
        + ", ".join(known_experiments()))


# --------------------------------------------------------------------------
# text


def parse_record(text: str, source: str = "<string>") -> Record:
    """Parse and validate the text of a record.

    Parameters
    ----------
    text : str
        The whole file content.
    source : str
        Name used in error messages (the file path when loading).

    Returns
    -------
    Record
        With ``path=None``; :func:`load_record` sets the path.

    Raises
    ------
    RecordError
        On the first fault, naming `source`, the line and the fault.
    """
    source = os.fspath(source)
    if not isinstance(text, str):
        raise TypeError(f"parse_record expects str, got {type(text).__name__}")
    if text.startswith("\ufeff"):
        text = text[1:]
    if not text.strip():
        raise RecordError(source, None, "empty file")
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in text.split("\n")]
    end = len(lines)
    while end and not lines[end - 1].strip():  # blank trailing lines are allowed
        end -= 1

    # metadata
    metadata: dict[str, str] = {}
    meta_lines: dict[str, int] = {}
    i = 0
    while i < end and lines[i].lstrip().startswith("#"):
        raw = lines[i].strip()
        match = _META_RE.match(raw)
        if not match or not match["value"]:
            raise RecordError(
                source, i + 1,
                f"metadata line not of the form '# key: value': {_q(raw)}")
        key, value = match["key"], match["value"]
        if key in metadata:
            raise RecordError(
                source, i + 1,
                f"duplicate metadata key {key!r} (first on line {meta_lines[key]})")
        metadata[key] = value
        meta_lines[key] = i + 1
        i += 1
    if "experiment" not in metadata:
        hint = ""
        for key in metadata:
            if key.lower() == "experiment":
                hint = f" (found {key!r}; keys are case-sensitive)"
        raise RecordError(
            source, None,
            f"missing metadata key 'experiment'{hint}: the file must begin with "
            "'# experiment: <kind>'")
    spec = _spec_for(source, metadata["experiment"], meta_lines["experiment"])

    # header
    if i >= end:
        raise RecordError(
            source, None,
            f"no header line: the file ends after the metadata (expected {spec.header!r})")
    header_line = i + 1
    raw = lines[i]
    if not raw.strip():
        raise RecordError(
            source, header_line,
            f"no header line: blank line where the header {spec.header!r} was expected")
    fields = [f.strip() for f in raw.split(",")]
    if all(_NUMBER_RE.match(f) for f in fields):
        raise RecordError(
            source, header_line,
            f"no header line: this line holds data; expected the header {spec.header!r}")
    names, units = [], []
    for k, f in enumerate(fields, start=1):
        match = _HEADER_RE.match(f)
        if not match or not match["name"] or not match["unit"].strip():
            raise RecordError(
                source, header_line,
                f"header column {k} {_q(f)} is not of the form 'name [unit]'")
        names.append(match["name"])
        units.append(match["unit"].strip())
    where = _Where(meta_lines, header_line, header_line + 1)
    _validate_columns(source, spec, names, units, where)

    # rows
    ncols = len(names)
    values: list[float] = []
    for j in range(i + 1, end):
        line_no = j + 1
        raw = lines[j]
        if not raw.strip():
            raise RecordError(source, line_no, "blank line inside the data")
        if raw.lstrip().startswith("#"):
            raise RecordError(
                source, line_no,
                "metadata line after the header (metadata must come first)")
        fields = raw.split(",")
        if len(fields) != ncols:
            raise RecordError(
                source, line_no,
                f"ragged row: {len(fields)} field(s), expected {ncols} "
                f"({', '.join(names)})")
        for name, f in zip(names, fields):
            f = f.strip()
            if not f:
                raise RecordError(source, line_no, f"empty field in column {name!r}")
            if _NUMBER_RE.match(f):
                value = float(f)
                if not math.isfinite(value):
                    raise RecordError(
                        source, line_no,
                        f"non-finite value {_q(f)} in column {name!r} "
                        "(overflows float64)")
            else:
                try:
                    value = float(f)
                except ValueError:
                    value = None
                if value is not None and not math.isfinite(value):
                    raise RecordError(
                        source, line_no, f"non-finite value {_q(f)} in column {name!r}")
                raise RecordError(
                    source, line_no, f"non-numeric value {_q(f)} in column {name!r}")
            values.append(value)
    data = np.array(values, dtype=np.float64).reshape(-1, ncols)
    _validate_data(source, spec, metadata, names, data, where)
    return Record(spec.name, metadata, tuple(names), tuple(units), data)


def _read_text(path) -> str:
    source = os.fspath(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise RecordError(source, None, "file not found") from None
    except IsADirectoryError:
        raise RecordError(source, None, "is a directory, not a record file") from None
    except PermissionError:
        raise RecordError(source, None, "cannot read file: permission denied") from None
    except OSError as exc:
        raise RecordError(source, None, f"cannot read file: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise RecordError(
            source, line,
            f"not valid UTF-8 (byte 0x{raw[exc.start]:02x} at offset {exc.start})"
        ) from None


def load_record(path) -> Record:
    """Read and validate the record file at `path`.

    Parameters
    ----------
    path : str or os.PathLike
        A record file (DESIGN section 4).

    Returns
    -------
    Record
        The validated record, with ``path`` set.

    Raises
    ------
    RecordError
        If the file is missing, unreadable, not UTF-8 or breaks the contract.
    """
    source = os.fspath(path)
    record = parse_record(_read_text(path), source=source)
    return replace(record, path=source)


def validate_file(path) -> Record:
    """Validate the record file at `path` (see :func:`load_record`).

    Parameters
    ----------
    path : str or os.PathLike
        A record file.

    Returns
    -------
    Record
        The record, if it is valid.

    Raises
    ------
    RecordError
        Naming the line and column of the first violation.
    """
    return load_record(path)


def format_record(record: Record) -> str:
    """Text of `record`: metadata in order, header, shortest round-trip values.

    ``parse_record(format_record(r))`` equals `r` bit for bit.

    Parameters
    ----------
    record : Record
        A record.

    Returns
    -------
    str
        The record file's text, ending with a newline.
    """
    out = [f"# {key}: {value}" for key, value in record.metadata.items()]
    out.append(",".join(record.columns))
    out.extend(",".join(map(repr, row)) for row in record.data.tolist())
    return "\n".join(out) + "\n"


def save_record(record: Record, path) -> Path:
    """Validate `record` and write it to `path` (UTF-8, ``\\n`` line ends).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    source = os.fspath(path)
    _validate_record(record, source)
    path = Path(path)
    path.write_text(format_record(record), encoding="utf-8", newline="\n")
    return path


def _validate_record(record: Record, source: str) -> None:
    spec = _spec_for(source, record.experiment, None)
    where = _Where()
    _validate_columns(source, spec, list(record.names), list(record.units), where)
    _validate_data(source, spec, record.metadata, list(record.names), record.data, where)


def make_record(experiment: str, columns: Mapping, **metadata) -> Record:
    """Build and validate a record from arrays.

    Parameters
    ----------
    experiment : str
        Experiment kind.
    columns : mapping of str to array_like
        Keyed ``"name [unit]"``, each a 1-D array of the same length; the
        mapping order is the column order.
    **metadata
        Further metadata, written after ``experiment`` in the given order;
        values are converted with ``str``.

    Raises
    ------
    RecordError
        Naming the source ``<make_record>`` and the fault (the row index where
        one applies).
    """
    source = "<make_record>"
    spec = _spec_for(source, experiment, None)
    meta = {"experiment": spec.name}
    for key, value in metadata.items():
        value = str(value).strip()
        fault = _check_metadata_entry(key, value)
        if fault:
            raise RecordError(source, None, fault)
        meta[key] = value
    names, units, arrays = [], [], []
    for label, values in columns.items():
        match = _HEADER_RE.match(str(label).strip())
        if not match or not match["name"] or not match["unit"].strip():
            raise RecordError(
                source, None, f"column key {label!r} is not of the form 'name [unit]'")
        name = match["name"]
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise RecordError(
                source, None,
                f"non-numeric values in column {name!r} (dtype {array.dtype})")
        if array.ndim != 1:
            raise RecordError(
                source, None,
                f"column {name!r} must be 1-D, got shape {array.shape}")
        names.append(name)
        units.append(match["unit"].strip())
        arrays.append(array.astype(np.float64))
    _validate_columns(source, spec, names, units, _Where())
    lengths = {len(a) for a in arrays}
    if len(lengths) > 1:
        raise RecordError(
            source, None,
            "ragged columns: lengths " + ", ".join(
                f"{n}={len(a)}" for n, a in zip(names, arrays)))
    data = np.column_stack(arrays) if arrays else np.empty((0, 0))
    _validate_data(source, spec, meta, names, data, _Where())
    return Record(spec.name, meta, tuple(names), tuple(units), data)
