"""Progress bar on stderr for the long simulations: ``with ProgressBar("label") as bar: bar(0.5)``.

A small adapter over :mod:`tqdm` with the call interface of the package's long loops (a callable taking the
fraction done, 0 ... 1, e.g. ``progress=`` of :func:`veloce_pin.sim.experiment.run`). Drawn only when the
stream (default stderr) is a terminal or when forced (``force=True``); otherwise silent, so logs and JSON on
stdout, and redirected stderr, stay clean. The bar closes itself when the fraction reaches 1 (or on leaving
the ``with`` block).
"""

from __future__ import annotations

import sys

from tqdm import tqdm

__all__ = ["ProgressBar"]

#: Resolution of the bar: the fraction is shown in steps of 1 / STEPS.
STEPS = 1000


class ProgressBar:
    """``bar = ProgressBar(label)``; ``bar(fraction)`` updates it; usable as a context manager."""

    def __init__(self, label: str, width: int = 30, force: bool | None = None, stream=None):
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = (bool(isatty()) if callable(isatty) else False) if force is None else bool(force)
        self._bar = tqdm(total=STEPS, desc=f"{label:<28s}", file=self.stream, disable=not self.enabled, leave=True,
                         bar_format="{desc} [{bar:" + str(int(width)) + "}] {percentage:5.1f}% {elapsed}",
                         ascii=" #", dynamic_ncols=False, mininterval=0.1)
        self._closed = False

    def __call__(self, fraction: float) -> None:
        if not self.enabled or self._closed:
            return
        n = int(round(min(max(float(fraction), 0.0), 1.0) * STEPS))
        if n > self._bar.n:
            self._bar.update(n - self._bar.n)
        if n >= STEPS:
            self.close()

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._bar.close()

    def __enter__(self) -> "ProgressBar":
        self(0.0)
        return self

    def __exit__(self, *exc) -> bool:
        if exc[0] is None:
            self(1.0)
        self.close()
        return False
