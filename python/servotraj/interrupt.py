"""Ctrl-C and SIGTERM during a long call into the C++ core.

Python runs signal handlers in the main thread between bytecodes, so while the main thread is inside
a core call nothing happens until the call returns. :func:`run_interruptible` makes the call from a
worker thread instead (the core releases the GIL while it plans) and waits for it in short steps:
the interrupt then reaches the main thread at once, the usual clean-ups run and the CLI exits
(130, or 143 for SIGTERM) while the abandoned worker ends with the process.
"""
from __future__ import annotations

import threading
from typing import Any, Callable, Dict

__all__ = ["run_interruptible"]

#: How often the waiting main thread looks for a pending signal (s).
POLL_S = 0.05


def run_interruptible(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``fn(*args, **kwargs)``, interruptible from the main thread; exceptions pass through unchanged.

    ``fn`` must release the GIL while it works (``py::gil_scoped_release`` in its binding); called
    from another thread than the main one, it simply runs there."""
    if threading.current_thread() is not threading.main_thread():
        return fn(*args, **kwargs)
    box: Dict[str, Any] = {}

    def work() -> None:
        try:
            box["value"] = fn(*args, **kwargs)
        except BaseException as e:  # handed to the caller below, whatever it is
            box["error"] = e

    worker = threading.Thread(target=work, name="servotraj-core", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(POLL_S)
    if "error" in box:
        raise box["error"]
    return box["value"]
