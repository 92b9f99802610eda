"""The progress bar of the experiments: simulated seconds done out of the expected total."""

from __future__ import annotations

import sys
from collections.abc import Callable


class Progress:
    """A tqdm bar in simulated seconds, with each finished case printed above it.

    ``total`` is what the experiment expects to simulate; sweeps that stop early (a target no
    trial holds) close the bar at what they did. ``log`` receives each case's line; the bar itself
    is drawn only when ``bar`` is true (the CLI), so tests and ``eval all`` can pass a plain
    callable instead.
    """

    def __init__(self, desc: str, total: float | None = None, log: Callable[[str], None] | None = None,
                 bar: bool = False):  # fmt: skip
        self._log = log
        self._bar = None
        if bar:
            from tqdm import tqdm

            self._bar = tqdm(
                total=round(total, 2) if total else None, desc=desc, unit="s", file=sys.stderr,
                dynamic_ncols=True, bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s "
                "simulated [{elapsed}<{remaining}]{postfix}",
            )  # fmt: skip

    def tick(self, seconds: float) -> None:
        """``seconds`` more of simulated time are done."""
        if self._bar is not None:
            if self._bar.total is not None:  # rounding in many small ticks must not pass the total
                seconds = min(seconds, self._bar.total - self._bar.n)
            self._bar.update(seconds)

    def __call__(self, message: str) -> None:
        """One case is finished: print its line (above the bar)."""
        if self._bar is not None:
            self._bar.write(message, file=sys.stderr)
        elif self._log is not None:
            self._log(message)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.total = self._bar.n  # a sweep that stopped early is complete
            self._bar.refresh()
            self._bar.close()


class Bar:
    """What the CLI hands to an experiment: draw a bar, print case lines through ``log``."""

    def __init__(self, log: Callable[[str], None] | None = None, enabled: bool = True):
        self.log, self.enabled = log, enabled


def start(progress, desc: str, total: float | None) -> Progress:
    """The experiment's progress from what its caller passed: a ``Bar``, a message callable or None."""
    if isinstance(progress, Bar):
        return Progress(desc, total, log=progress.log, bar=progress.enabled)
    return Progress(desc, total, log=progress)
