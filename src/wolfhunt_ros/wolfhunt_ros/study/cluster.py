"""The cluster backend of ``wolfhunt-experiments --cluster ADDRESS``: Dask distributed.

The runs go to the workers of a running Dask scheduler as tasks of :data:`CHUNK` runs each,
with keys unique to the experiment. The scheduler re-runs the tasks of a worker that is lost
(up to ``distributed.scheduler.allowed-failures`` times, 3 by default); the client keeps each
task's result once, by its place in the experiment, so a task run twice still gives one row
per run. A run depends only on its job, and the workers must run the same code as the client
(the same ``wolfhunt_ros`` sources, Python and NumPy: :func:`code_fingerprint`, checked by
every task), so the rows are those of a local run, bit for bit.

``distributed`` is imported only when a backend is made: the local path does not need it.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import os
import platform
import socket
import uuid
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ..core.config import ConfigError

CHUNK = 4
"""Runs per task (as the local pool's chunks)."""
CONNECT_TIMEOUT_S = 10.0


class WorkerCodeMismatch(RuntimeError):
    """A worker's code differs from the client's: its results could differ too."""


@functools.cache
def code_fingerprint() -> str:
    """A hash of everything a run's result depends on here: the sources, Python, NumPy."""
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256(f"{platform.python_version()} numpy {np.__version__}".encode())
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def run_chunk(items: list[Any], function: Callable[[Any], Any], fingerprint: str
              ) -> list[Any]:
    """A task: ``function`` of each item, on a worker whose code has this fingerprint."""
    mine = code_fingerprint()
    if mine != fingerprint:
        raise WorkerCodeMismatch(
            f"a worker (host {socket.gethostname()}, pid {os.getpid()}) runs other "
            f"wolfhunt_ros code (fingerprint {mine}, the client's {fingerprint}): install "
            "the same sources, Python and NumPy on every worker")
    return [function(item) for item in items]


ADDRESS_ALLOWED = "a Dask scheduler's address, tcp://HOST:PORT (e.g. tcp://scheduler:8786)"


def check_address(address: str) -> None:
    """:class:`ConfigError` unless ``address`` is ``tcp://HOST:PORT``."""
    scheme, sep, rest = address.partition("://")
    host, _, port = rest.rpartition(":")
    if not sep or scheme != "tcp" or not host or not port.isdigit() \
            or not 0 < int(port) < 65536:
        raise ConfigError("--cluster", f"{address!r} is not an address", ADDRESS_ALLOWED)


class ClusterBackend:
    """``imap`` over a Dask cluster's workers; connects on creation (bad address: exit 2)."""

    def __init__(self, address: str) -> None:
        check_address(address)
        from distributed import Client

        try:
            self._client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ConfigError("--cluster", f"cannot connect to {address!r} ({message})",
                              f"{ADDRESS_ALLOWED}, of a running scheduler") from None
        workers = self._client.nthreads()
        self.jobs = sum(workers.values())
        self.where = (f"the Dask cluster at {address} ({len(workers)} workers, {self.jobs} "
                      "threads at the start)")
        self._experiment = uuid.uuid4().hex
        self._tasks = itertools.count()

    def __enter__(self) -> Callable[[Callable[[Any], Any], Iterable[Any]], Iterator[Any]]:
        """The cluster's ``imap``."""
        return self.imap

    def __exit__(self, *exc: object) -> None:
        """Disconnect from the scheduler."""
        self._client.close()

    def imap(self, function: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]:
        """``function`` of every item, in the order the tasks finish."""
        from distributed import as_completed

        listed = list(items)
        chunks = [listed[i:i + CHUNK] for i in range(0, len(listed), CHUNK)]
        keys = [f"wolfhunt-{self._experiment}-{next(self._tasks)}" for _ in chunks]
        futures = self._client.map(run_chunk, chunks, key=keys, function=function,
                                   fingerprint=code_fingerprint(), pure=False)
        try:
            for future in as_completed(futures, loop=self._client.loop):
                results = future.result()
                future.release()
                yield from results
        finally:
            self._client.cancel([f for f in futures if not f.done()])
