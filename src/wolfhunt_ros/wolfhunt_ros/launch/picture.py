"""``hunt.png``, drawn by a child process that imports matplotlib while the hunt runs."""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from multiprocessing.connection import Connection
from pathlib import Path

from ..core.io import read_jsonl
from ..core.scenario import Scenario


class Picture:
    """``hunt.png``, drawn in a child process while the launcher goes on.

    :meth:`prepare` forks the child early, at a lower priority, so that it imports
    matplotlib while the hunt runs, mostly on the CPU time the graph leaves; :meth:`start`
    tells it to draw, once the trace is complete; :meth:`finish` waits for it (or draws
    here, if it was never told).
    """

    #: The drawing child's niceness: low enough that its import delays no step of the
    #: hunt, not so low that its drawing, after the hunt, waits for the bag check (with the
    #: idle policy it did, on 2 cores: 0.2-0.3 s longer).
    NICE = 5

    def __init__(self, trace_path: Path, scenario: Scenario, path: Path) -> None:
        self.trace_path, self.scenario, self.path = trace_path, scenario, path
        self._process: multiprocessing.process.BaseProcess | None = None
        self._go: Connection | None = None
        self._told = False

    def prepare(self) -> None:
        """Fork the drawing child; it waits to be told to draw."""
        context = multiprocessing.get_context("fork")
        theirs, self._go = context.Pipe(duplex=False)
        self._process = context.Process(
            target=_draw_when_told,
            args=(theirs, self._go, self.trace_path, self.scenario, self.path), daemon=True)
        self._process.start()
        theirs.close()

    def start(self) -> None:
        """Draw now (the trace must be complete)."""
        if self._process is not None and self._go is not None and self._drawable():
            try:
                self._go.send(True)
            except OSError:  # the child is gone (it could not import matplotlib?)
                return  # finish() draws here
            self._told = True

    def finish(self) -> None:
        """Draw now if the child was not told to; wait for it; say where it is."""
        self.cancel()
        if not self._told:
            if not self._drawable():
                print("run_demo: no summary picture: the trace has no iteration (the run "
                      "ended before its first)", file=sys.stderr)
                return
            _draw(self.trace_path, self.scenario, self.path)
        code = 0 if not self._told or self._process is None else self._process.exitcode
        if code == 0:
            print(f"run_demo: summary picture {self.path}")
        else:
            print(f"run_demo: the summary picture could not be drawn (exit code {code})",
                  file=sys.stderr)

    def _drawable(self) -> bool:
        """Whether the trace has a line to draw."""
        return self.trace_path.is_file() and self.trace_path.stat().st_size > 0

    def cancel(self) -> None:
        """Let the child go (drawing if it was told to, else at once) and wait for it."""
        if self._go is not None:
            self._go.close()
            self._go = None
        if self._process is not None:
            if not self._told:
                self._process.terminate()  # it may still be importing
            self._process.join()


def _draw_when_told(go: Connection, parents: Connection, trace_path: Path,
                    scenario: Scenario, path: Path) -> None:
    """The drawing child: import the plotting code, then draw if ``go`` says so.

    ``parents``, the parent's end of the pipe, is closed here, so that the parent's closing
    it without a word ends the child.
    """
    parents.close()
    # The pipe says when to draw and when to end: a Ctrl-C to the launcher's process group
    # is the launcher's to handle (which then closes the pipe).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.nice(Picture.NICE)
    from ..tools import plot  # noqa: F401, PLC0415 - matplotlib, imported while the hunt runs

    try:
        told = go.recv()
    except EOFError:
        return
    if told:
        _draw(trace_path, scenario, path)


def _draw(trace_path: Path, scenario: Scenario, path: Path) -> None:
    from ..tools.plot import summary_figure  # noqa: PLC0415 - matplotlib only when drawing
    from ..tools.plot_input import Hunt  # noqa: PLC0415

    summary_figure(Hunt.from_trace(read_jsonl(trace_path), scenario), scenario, path,
                   scenario.seed, scenario.max_iterations)
