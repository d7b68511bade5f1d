"""Checksums of the records under ``data/``.

``data/MANIFEST.sha256`` holds one line ``<sha256>  <relative path>`` per
``.csv`` file under the data folder, sorted by path, in the format of
``sha256sum`` (so ``cd data && sha256sum -c MANIFEST.sha256`` also checks it).
Files and folders whose name begins with ``.`` (such as
``.ipynb_checkpoints``) are not records and are skipped.
"""
from __future__ import annotations

import hashlib
import re
from pathlib import Path

__all__ = ["MANIFEST_NAME", "sha256_file", "write_manifest", "verify_manifest"]

MANIFEST_NAME = "MANIFEST.sha256"

_LINE_RE = re.compile(r"^(?P<digest>[0-9a-f]{64})  (?P<path>\S.*)$")


def sha256_file(path) -> str:
    """Hex SHA-256 of the bytes of the file at `path`.

    Parameters
    ----------
    path : str or os.PathLike
        A file.

    Returns
    -------
    str
        64 lowercase hexadecimal digits.
    """
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def _records(data_dir: Path) -> list[str]:
    """Sorted POSIX paths, relative to `data_dir`, of the .csv files under it."""
    found = []
    for path in data_dir.rglob("*.csv"):
        rel = path.relative_to(data_dir)
        if any(part.startswith(".") for part in rel.parts) or not path.is_file():
            continue
        found.append(rel.as_posix())
    return sorted(found)


def write_manifest(data_dir) -> Path:
    """Write ``<data_dir>/MANIFEST.sha256`` for every .csv under `data_dir`.

    Returns
    -------
    pathlib.Path
        The manifest written.
    """
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise NotADirectoryError(f"{data_dir}: not a directory")
    lines = [f"{sha256_file(data_dir / rel)}  {rel}\n" for rel in _records(data_dir)]
    manifest = data_dir / MANIFEST_NAME
    manifest.write_text("".join(lines), encoding="utf-8", newline="\n")
    return manifest


def verify_manifest(data_dir) -> list[str]:
    """Check the records under `data_dir` against its manifest.

    Returns
    -------
    list of str
        One sentence per problem: manifest missing or malformed, a listed file
        missing, a changed checksum, a .csv file not in the manifest.  Empty
        when everything matches.
    """
    data_dir = Path(data_dir)
    manifest = data_dir / MANIFEST_NAME
    if not manifest.is_file():
        return [f"{manifest}: manifest missing (run write_manifest)"]
    problems: list[str] = []
    listed: dict[str, str] = {}
    text = manifest.read_text(encoding="utf-8")
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        match = _LINE_RE.match(line)
        if not match:
            problems.append(
                f"{manifest}: line {number}: not of the form '<sha256>  <path>': {line!r}")
            continue
        rel = match["path"]
        if rel in listed:
            problems.append(f"{manifest}: line {number}: {rel} listed twice")
            continue
        listed[rel] = match["digest"]
    for rel, digest in listed.items():
        path = data_dir / rel
        if not path.is_file():
            problems.append(f"{rel}: missing (listed in {MANIFEST_NAME})")
        elif sha256_file(path) != digest:
            problems.append(f"{rel}: checksum changed (sha256 {digest[:12]}... expected)")
    for rel in _records(data_dir):
        if rel not in listed:
            problems.append(f"{rel}: not in {MANIFEST_NAME}")
    return problems
