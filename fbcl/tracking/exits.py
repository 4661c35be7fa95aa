"""How a run ended: the MLflow status an exception (or none) stands for, and SIGTERM (``kill``) turned
into an exception that unwinds through the ``with`` blocks, so a killed run ends KILLED with
everything it logged."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from typing import Any

_SIGTERM_EXIT = 128 + int(signal.SIGTERM)  # the shell's exit code for a process ended by SIGTERM


def exit_status(exc: BaseException | None) -> tuple[str, str | None]:
    """(status, error) of a run ended by ``exc``: FINISHED, KILLED (Ctrl-C, SIGTERM) or FAILED."""
    if exc is None:
        return "FINISHED", None
    if isinstance(exc, KeyboardInterrupt):
        return "KILLED", "KeyboardInterrupt"
    if isinstance(exc, SystemExit):
        if exc.code in (0, None):
            return "FINISHED", None
        if exc.code == _SIGTERM_EXIT:
            return "KILLED", "SIGTERM"
        return "FAILED", f"SystemExit({exc.code!r})"
    return "FAILED", f"{type(exc).__name__}: {exc}"


def raise_on_sigterm(signum: int, frame: Any) -> None:
    # unwinds through the `with` block so the run ends KILLED and nothing logged is lost
    raise SystemExit(128 + signum)


def take_sigterm() -> Callable[[], None] | None:
    """In the main thread, where no one handles SIGTERM yet: handle it with :func:`raise_on_sigterm`
    and return what puts the previous handler back; else (a launcher, an outer Tracker already
    handles it, or not the main thread) leave it and return None."""
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = signal.getsignal(signal.SIGTERM)
    if previous not in (signal.SIG_DFL, None):
        return None
    signal.signal(signal.SIGTERM, raise_on_sigterm)

    def give_back() -> None:
        signal.signal(signal.SIGTERM, previous or signal.SIG_DFL)

    return give_back


@contextlib.contextmanager
def sigterm_as_exit() -> Iterator[None]:
    """For the block, in the main thread: ``kill`` raises SystemExit(143), whoever handled it before."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, raise_on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
