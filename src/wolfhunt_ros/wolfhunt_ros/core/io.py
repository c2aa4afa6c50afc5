"""Writing run results so that a file is either complete or visibly not there.

Each writer writes a sibling ``<name>.partial`` file, flushes it to disk and renames it
over the destination; a run cut short leaves at most a ``.partial`` file, never a
truncated result under the real name. A destination that is not a file (a device such as
``/dev/stdout``, a FIFO) is written in place: a rename would replace it. A folder is
refused (:class:`IsADirectoryError`) before anything is written.
"""

from __future__ import annotations

import csv
import errno
import io
import json
import os
import stat
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any


def _partial_of(path: Path) -> Path:
    """The file to write for ``path``, which is then renamed to it unless it is ``path``.

    ``<name>.partial`` beside it (its folder made), or ``path`` itself when that is an
    existing non-file (a device, a FIFO: a rename would replace it).

    :raises IsADirectoryError: ``path`` is a folder.
    """
    try:
        mode = path.stat().st_mode
    except OSError:  # not there (yet)
        mode = stat.S_IFREG
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
    if not stat.S_ISREG(mode):
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    return path.with_name(path.name + ".partial")


def unwritable_reason(path: str | Path, exc: OSError, folder: bool = False) -> str:
    """Why ``path`` (a file, or with ``folder`` a folder) could not be written, for an error.

    A file on the way that should be a folder (``README.md/x``: the OS says "File exists"
    or "Not a directory") is named; else the OS's reason.
    """
    path = Path(path)
    for ancestor in ([path] if folder else []) + list(path.parents):  # the nearest first
        if os.path.exists(ancestor):  # False, not an error, where it may not be looked at
            if not os.path.isdir(ancestor):
                return f"{ancestor} is a file, not a folder"
            break
    return exc.strerror or str(exc)


def _atomic_write(path: Path, chunks: Iterable[str | bytes]) -> None:
    partial = _partial_of(path)
    with partial.open("wb") as stream:
        for chunk in chunks:
            stream.write(chunk.encode("utf-8") if isinstance(chunk, str) else chunk)
        stream.flush()
        if partial != path:
            os.fsync(stream.fileno())
    if partial != path:
        os.replace(partial, path)


def write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as one JSON document (floats round-trip exactly)."""
    _atomic_write(Path(path), [json.dumps(data, indent=2, allow_nan=False), "\n"])


def write_jsonl(path: str | Path, rows: Iterable[Any]) -> None:
    """Write one JSON document per line."""
    _atomic_write(Path(path), (json.dumps(row, allow_nan=False) + "\n" for row in rows))


class JsonlStream:
    """A JSON Lines file written a line at a time, as ``<name>.partial`` until closed.

    Each line is flushed as it is written, so a process that dies leaves every line so far
    in the ``.partial`` file; :meth:`close` syncs the file and renames it to its name. The
    memory used does not grow with the number of lines.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._partial = _partial_of(self.path)
        self._stream: io.TextIOWrapper | None = self._partial.open("w", encoding="utf-8")

    def write(self, row: Any) -> None:
        """Append one JSON document."""
        assert self._stream is not None, "the stream is closed"
        self._stream.write(json.dumps(row, allow_nan=False) + "\n")
        self._stream.flush()

    def close(self) -> None:
        """Sync and rename the file to its name (once; later calls do nothing)."""
        if self._stream is None:
            return
        renamed = self._partial != self.path  # not written in place
        if renamed:
            os.fsync(self._stream.fileno())
        self._stream.close()
        self._stream = None
        if renamed:
            os.replace(self._partial, self.path)


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    """Write a CSV file with a header line."""
    def lines() -> Iterable[str]:
        for row in (header, *rows):
            buffer = io.StringIO()
            csv.writer(buffer, lineterminator="\n").writerow(row)
            yield buffer.getvalue()
    _atomic_write(Path(path), lines())


def write_text(path: str | Path, text: str) -> None:
    """Write a text file."""
    _atomic_write(Path(path), [text])


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write a binary file (e.g. a PNG figure)."""
    _atomic_write(Path(path), [data])


def read_jsonl(path: str | Path) -> list[Any]:
    """Read a JSON Lines file.

    :raises ValueError: a line is not JSON; the message gives the file's line number.
    """
    rows = []
    with Path(path).open(encoding="utf-8") as stream:
        for number, line in enumerate(stream, 1):
            if not line.strip():
                continue
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError as exc:
                raise ValueError(f"line {number}, column {exc.colno}: {exc.msg}") from None
    return rows
