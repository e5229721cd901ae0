"""A minimal text progress bar on stderr (no dependency): ``with ProgressBar("label") as bar: bar(0.5)``.

Drawn only when stderr is a terminal or when forced (``force=True``); otherwise silent, so logs and
JSON on stdout stay clean.
"""

from __future__ import annotations

import sys
import time


class ProgressBar:
    def __init__(self, label: str, width: int = 30, force: bool | None = None, stream=None):
        self.label, self.width = label, width
        self.stream = sys.stderr if stream is None else stream
        self.enabled = self.stream.isatty() if force is None else force
        self._t0 = time.perf_counter()
        self._last = -1.0

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        f = min(max(float(fraction), 0.0), 1.0)
        if f - self._last < 0.01 and f < 1.0:
            return
        self._last = f
        n = int(round(f * self.width))
        el = time.perf_counter() - self._t0
        self.stream.write(f"\r{self.label:<28s} [{'#' * n}{'.' * (self.width - n)}] {100 * f:5.1f}% {el:6.1f} s")
        self.stream.flush()

    def __enter__(self):
        self(0.0)
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self(1.0)
            self.stream.write("\n")
            self.stream.flush()
        return False
