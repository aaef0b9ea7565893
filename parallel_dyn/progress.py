"""Progress bars, one place for all of them (studies, simulations, the report, the bench): a tqdm bar when
the stream (stderr) is a terminal, otherwise plain lines such as

    runs: 120/7000 (1.7%) 00:41 elapsed

written when the bar has moved a tenth of its total or `PLAIN_EVERY_S` seconds have passed since the
line before, and at the end, with no carriage return or escape code: a log or a CI job's output reads
line by line. Progress never goes to stdout, which is left to a command's results (`--json`)."""
from __future__ import annotations

import sys
import time

PLAIN_EVERY_S = 10.0  # a plain line at least this often while the bar moves [s]
PLAIN_STEPS = 10  # and one each time it has moved 1/PLAIN_STEPS of its total


def _elapsed(s: float) -> str:
    m, s = divmod(int(s), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class PlainBar:
    """The non-terminal bar: the tqdm calls this module uses (update, n and refresh, set_postfix_str, close)."""

    def __init__(self, total, desc, initial=0, stream=None):
        self.total, self.desc, self.n = total, desc, initial
        self.stream = stream if stream is not None else sys.stderr
        self.postfix = ""
        self._t0 = self._said_t = time.monotonic()
        self._said_n = initial
        self._closed = False

    def line(self) -> str:
        pct = f" ({100.0 * self.n / self.total:.1f}%)" if self.total else ""
        post = f" [{self.postfix}]" if self.postfix else ""
        return f"{self.desc}: {self.n}/{self.total}{pct} {_elapsed(time.monotonic() - self._t0)} elapsed{post}"

    def _say(self):
        self.stream.write(self.line() + "\n")
        self.stream.flush()
        self._said_n, self._said_t = self.n, time.monotonic()

    def refresh(self):
        if self._closed or self.n == self._said_n:
            return
        if (self.total and self.n >= self.total) or PLAIN_STEPS * (self.n - self._said_n) >= self.total \
                or time.monotonic() - self._said_t >= PLAIN_EVERY_S:
            self._say()

    def update(self, k=1):
        self.n += k
        self.refresh()

    def set_postfix_str(self, text):
        self.postfix = text

    def close(self):
        """The last line, where it moved since the one before (an interrupted bar says where it stopped)."""
        if not self._closed and self.n != self._said_n:
            self._say()
        self._closed = True


def bar(total, desc, unit="it", initial=0, leave=True, unit_scale=False, stream=None):
    """A progress bar on `stream` (default stderr): tqdm on a terminal, else a `PlainBar`."""
    stream = stream if stream is not None else sys.stderr
    if not (hasattr(stream, "isatty") and stream.isatty()):
        return PlainBar(total, desc, initial, stream)
    from tqdm import tqdm  # tqdm: 15-20 ms at start-up (with its logging), only a progress bar needs it
    return tqdm(total=total, desc=desc, initial=initial, unit=unit, unit_scale=unit_scale, leave=leave,
                file=stream, dynamic_ncols=True)


def iterate(items, desc, unit="it", leave=True, stream=None):
    """The items of a sequence, with a bar advancing after each one."""
    b = bar(len(items), desc, unit, leave=leave, stream=stream)
    try:
        for it in items:
            yield it
            b.update(1)
    finally:
        b.close()


class Bars:
    """Bars by label fed with absolute counts, `bars(label, k, n)` (the report's `Context.progress`, an
    experiment's phases), each closed when it reaches n; `close()` closes the unfinished ones (after an
    interruption, so that a message starts a line of its own)."""

    def __init__(self, unit="step", stream=None):
        self.unit, self.stream, self.open = unit, stream, {}

    def __call__(self, label, k, n):
        if label not in self.open:
            self.open[label] = bar(n, label, self.unit, leave=False, unit_scale=True, stream=self.stream)
        b = self.open[label]
        b.n = k
        b.refresh()
        if k >= n:
            self.open.pop(label).close()

    def close(self):
        for b in self.open.values():
            b.close()
        self.open.clear()


def steps(desc, unit="step", stream=None):
    """A progress(k, n) callback (a simulation's: every 1000 control periods) of one bar named `desc`, with
    `.close()`."""
    bars = Bars(unit, stream)

    def cb(k, n):
        bars(desc, k, n)
    cb.close = bars.close
    return cb
