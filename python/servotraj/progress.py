"""Progress feedback for long runs, on stderr so that ``--json`` output on stdout stays clean.

:func:`progress` gives a bar from tqdm when it is installed and stderr is a terminal, and
otherwise a plain counter that prints a line at most every 10% (so logs stay short). With
``quiet=True`` it prints nothing. The same object serves as a callback for code that reports
``(done, total)``, such as a C++ search or matplotlib's animation writer.

Example::

    with progress(len(frames), "frames", quiet=args.quiet) as bar:
        for f in frames:
            render(f)
            bar.update()
"""
from __future__ import annotations

import sys
import time
from typing import IO, Iterable, Iterator, Optional, TypeVar

__all__ = ["Progress", "progress", "track", "have_tqdm"]

T = TypeVar("T")
_STEP = 0.25  # the plain counter reports at each quarter...
_MIN_INTERVAL_S = 1.0  # ...but not more often than this

try:  # tqdm is a dependency, but a plain counter keeps servotraj usable without it.
    from tqdm import tqdm as _tqdm
except ImportError:  # pragma: no cover - exercised by test_progress with tqdm hidden
    _tqdm = None


def have_tqdm() -> bool:
    """True when tqdm can be imported (then terminals get a real progress bar)."""
    return _tqdm is not None


class Progress:
    """A progress indicator over ``total`` steps; use :func:`progress` to make one."""

    def __init__(self, total: Optional[int], desc: str, quiet: bool = False, stream: Optional[IO[str]] = None,
                 use_tqdm: Optional[bool] = None, unit: str = "it"):
        self.total = None if total is None else int(total)  #: steps expected (None: unknown)
        self.desc = desc  #: label printed before the count
        self.done = 0  #: steps completed so far
        self.quiet = quiet  #: print nothing at all
        self.info: dict = {}  #: shown beside the count (see :meth:`note`)
        self.unit = unit  #: what is counted ("frame", "level"); "it" prints no unit
        self._stream = stream if stream is not None else sys.stderr
        if use_tqdm is None:
            use_tqdm = _tqdm is not None and getattr(self._stream, "isatty", lambda: False)()
        self._bar = None
        if not quiet and use_tqdm and _tqdm is not None:
            self._bar = _tqdm(total=self.total, desc=desc, unit=unit, file=self._stream, leave=False,
                              dynamic_ncols=True)
        self._next_report = _STEP
        self._t0 = self._last = time.monotonic()
        self._closed = False

    def update(self, n: int = 1) -> None:
        """Record ``n`` more steps done."""
        self.done += n
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.update(n)
            return
        if self.total:
            fraction = self.done / self.total
            if fraction + 1e-12 >= self._next_report and self.done < self.total:
                now = time.monotonic()
                if now - self._last >= _MIN_INTERVAL_S:
                    self._print(f"{self.desc}: {self.done}/{self.total}{self._unit()} ({100 * fraction:.0f}%)"
                                f"{self._info()}")
                    self._last = now
                while self._next_report <= fraction + 1e-12:
                    self._next_report += _STEP

    def note(self, **info: object) -> None:
        """Show ``info`` (e.g. ``nodes=619``) beside the count from now on."""
        self.info.update(info)
        if self._bar is not None and not self.quiet:
            self._bar.set_postfix(self.info, refresh=False)

    def __call__(self, done: int, total: Optional[int] = None, **info: object) -> None:
        """Callback form: set the absolute count ``done`` (and ``total`` if it changed, and ``info``)."""
        if info:
            self.note(**info)
        if total is not None and total != self.total:
            self.total = int(total)
            if self._bar is not None:
                self._bar.total = self.total
                self._bar.refresh()
        self.update(int(done) - self.done)

    def close(self) -> None:
        """Finish the indicator; the plain counter prints one final line with the elapsed time."""
        if self._closed:
            return
        self._closed = True
        if self._bar is not None:
            self._bar.close()
        elif not self.quiet:
            count = (f"{self.done}/{self.total}" if self.total else f"{self.done}") + self._unit()
            self._print(f"{self.desc}: {count} done in {time.monotonic() - self._t0:.1f} s{self._info()}")

    def _unit(self) -> str:
        return f" {self.unit}s" if self.unit and self.unit != "it" else ""

    def _info(self) -> str:
        return "".join(f", {k} {v}" for k, v in self.info.items())

    def _print(self, line: str) -> None:
        print(line, file=self._stream, flush=True)

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def progress(total: Optional[int], desc: str, quiet: bool = False, **kwargs) -> Progress:
    """A :class:`Progress` over ``total`` steps labelled ``desc``; silent when ``quiet``."""
    return Progress(total, desc, quiet=quiet, **kwargs)


def track(items: Iterable[T], desc: str, total: Optional[int] = None, quiet: bool = False, **kwargs) -> Iterator[T]:
    """Iterate over ``items`` while showing progress (``total`` defaults to ``len(items)``)."""
    if total is None:
        try:
            total = len(items)  # type: ignore[arg-type]
        except TypeError:
            total = None
    with Progress(total, desc, quiet=quiet, **kwargs) as bar:
        for item in items:
            yield item
            bar.update()
