"""The progress of a sweep on stderr: a tqdm bar in a terminal, else a periodic line with the time left."""

from __future__ import annotations

import math
import sys
import time

from ..errors import ParameterError


class Progress:
    """Progress of a sweep on stderr: a tqdm bar in a terminal if tqdm is installed, else a periodic line.

    Parameters
    ----------
    total : int
        Runs to do in this call.
    skipped : int
        Runs already recorded (not rerun).
    mode : {"auto", "tqdm", "line", "off"}
        "auto": tqdm when installed and stderr is a terminal, else lines.
    interval : float
        Seconds between two progress lines.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, total: int, skipped: int, *, mode: str = "auto", interval: float = 10.0, stream=None):
        self.total, self.skipped, self.interval = total, skipped, interval
        self.stream = sys.stderr if stream is None else stream
        self.start = self.last = time.perf_counter()
        self.counts = {"ok": 0, "failed": 0, "crashed": 0}
        self.mode = mode
        self.bar = _bar(total, mode, self.stream) if total else None
        if self.bar is None and mode != "off" and total:
            self._print(f"sweep: {total} runs to do" + (f", {skipped} already done" if skipped else ""))

    def _print(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    @property
    def done(self) -> int:
        """Runs finished in this call.

        Returns
        -------
        int
        """
        return sum(self.counts.values())

    def eta(self) -> float:
        """Estimated seconds left: the mean wall time per finished run times the runs left.

        Returns
        -------
        float
            NaN before the first run finished.
        """
        if not self.done:
            return math.nan
        return (time.perf_counter() - self.start) / self.done * (self.total - self.done)

    def update(self, status: str) -> None:
        """Count one finished run.

        Parameters
        ----------
        status : {"ok", "failed", "crashed"}
        """
        self.counts[status] = self.counts.get(status, 0) + 1
        if self.bar is not None:
            self.bar.update(1)
            bad = {k: v for k, v in self.counts.items() if k != "ok" and v}
            if bad:
                self.bar.set_postfix(bad, refresh=False)
            return
        now = time.perf_counter()
        if self.mode != "off" and (now - self.last >= self.interval or self.done == self.total):
            self.last = now
            self._print(self.line())

    def line(self) -> str:
        """One progress line: counts, elapsed time, time left.

        Returns
        -------
        str
        """
        elapsed = time.perf_counter() - self.start
        bad = ", ".join(f"{v} {k}" for k, v in self.counts.items() if k != "ok" and v)
        left = self.eta()
        eta = "" if math.isnan(left) or self.done == self.total else f", about {_duration(left)} left"
        return (f"sweep: {self.done}/{self.total} runs" + (f" ({bad})" if bad else "")
                + f", {_duration(elapsed)} elapsed" + eta)

    def close(self, note: str = "") -> None:
        """Close the bar.

        Parameters
        ----------
        note : str
            Printed last (e.g. how to resume), unless progress is off.
        """
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        if note and self.mode != "off":
            self._print(note)


def _bar(total: int, mode: str, stream):
    """A tqdm bar when ``mode`` asks for one ("tqdm", or "auto" on a terminal) and tqdm is installed, else None."""
    if mode not in ("auto", "tqdm"):
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError as err:
        if mode == "tqdm":
            raise ParameterError("progress='tqdm' needs tqdm: pip install tqdm (or exu_floatbeam[progress])") from err
        return None
    if mode == "auto" and not getattr(stream, "isatty", lambda: False)():
        return None
    return tqdm(total=total, unit="run", desc="sweep", file=stream, dynamic_ncols=True)


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.1f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"
