"""Writing run results so that a file is either complete or visibly not there.

Each writer writes a sibling ``<name>.partial`` file, flushes it to disk and renames it
over the destination; a run cut short leaves at most a ``.partial`` file, never a
truncated result under the real name.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any


def _atomic_write(path: Path, chunks: Iterable[str | bytes]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    with partial.open("wb") as stream:
        for chunk in chunks:
            stream.write(chunk.encode("utf-8") if isinstance(chunk, str) else chunk)
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(partial, path)


def write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as one JSON document (floats round-trip exactly)."""
    _atomic_write(Path(path), [json.dumps(data, indent=2, allow_nan=False), "\n"])


def write_jsonl(path: str | Path, rows: Iterable[Any]) -> None:
    """Write one JSON document per line."""
    _atomic_write(Path(path), (json.dumps(row, allow_nan=False) + "\n" for row in rows))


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
    """Read a JSON Lines file."""
    with Path(path).open(encoding="utf-8") as stream:
        return [json.loads(line) for line in stream if line.strip()]
