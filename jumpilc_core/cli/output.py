"""What the ``jumpilc`` sub-commands print: one JSON summary line, rounded numbers, and progress on stderr."""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager


def print_json(obj: dict) -> None:
    """Print ``obj`` as one JSON line on stdout."""
    from ..io import files

    print(files.to_json(obj), flush=True)


def rnd(v, nd: int = 3):
    """Round a float (None passes through) for reports."""
    return None if v is None else round(float(v), nd)


def _seconds(s: float) -> str:
    """A duration for a person: ``12 s``, ``4.5 min``, ``1.2 h``."""
    if s < 100:
        return f"{s:.0f} s"
    if s < 6000:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


class Progress:
    """Progress of ``total`` steps on ``stream``: a tqdm bar on a terminal, else one plain line per step.

    :meth:`update` marks one step done (with an optional line about it); :meth:`write` prints a line
    that is not a step (e.g. a log line) without breaking the bar. Use it through :func:`progress`.
    """

    def __init__(self, total: int, desc: str = "", unit: str = "it", initial: int = 0, stream=None):
        self.total, self.desc, self.initial, self.n = int(total), desc, int(initial), int(initial)
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._t0 = time.perf_counter()
        self._lock = threading.Lock()  # log lines may come from another thread (Dask's forwarded logging)
        self._bar = None
        if self.tty:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, initial=self.initial, desc=desc or None, unit=unit, file=self.stream,
                             dynamic_ncols=True)

    def counter(self) -> str:
        """``[i/total, elapsed, ~left]``: steps done, time since the start, estimate of the time left."""
        elapsed = time.perf_counter() - self._t0
        done_here = self.n - self.initial
        left = "" if done_here <= 0 else f", ~{_seconds(elapsed / done_here * max(self.total - self.n, 0))} left"
        return f"[{self.n}/{self.total}, {_seconds(elapsed)}{left}]"

    def update(self, line: str | None = None) -> None:
        """One step done; ``line`` says which (printed above the bar, or after the counter off a terminal)."""
        with self._lock:
            self.n += 1
            if self._bar is not None:
                if line:
                    self._bar.write(line, file=self.stream)
                self._bar.update(1)
            else:
                self._print(f"{self.counter()} {line or self.desc}".rstrip())

    def write(self, line: str) -> None:
        """Print ``line`` (not a step) on the stream, above the bar on a terminal."""
        with self._lock:
            if self._bar is not None:
                self._bar.write(line, file=self.stream)
            else:
                self._print(line)

    def _print(self, text: str) -> None:
        self.stream.write(text + "\n")  # one write: lines from two threads do not interleave
        self.stream.flush()

    def close(self) -> None:
        """Close the bar (a no-op off a terminal)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


@contextmanager
def progress(total: int, desc: str = "", unit: str = "it", *, initial: int = 0, stream=None) -> Iterator[Progress]:
    """A :class:`Progress` of ``total`` steps on ``stream`` (default ``sys.stderr``), closed at the end.

    On a terminal (``stream.isatty()``) a tqdm bar with the elapsed time and an estimate of what is
    left; lines go above it through ``tqdm.write``. Otherwise (logs, CI, papermill) one plain line per
    step: ``[3/20, 12 s, ~68 s left] <line>``. ``initial`` steps are done before the start (a resumed
    run); the estimate uses the steps of this call only.
    """
    p = Progress(total, desc, unit, initial, stream)
    try:
        yield p
    finally:
        p.close()
