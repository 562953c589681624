"""Signals: SIGINT (Ctrl-C) and SIGTERM (what schedulers send) end a stage as Ctrl-C does.

:func:`signals_as_interrupts` installs, in the main thread, a handler for both signals that records
the request and raises ``KeyboardInterrupt``; every stage of a run catches that and keeps what was
computed (``docs/robustness.md``). Code that runs inside a C library which swallows the exception
(IPOPT under CasADi reports ``NonIpopt_Exception_Thrown`` and returns) asks :func:`requested`
afterwards and raises it again with :func:`raise_if_requested`. A second signal while the first
is being handled (the result being written, the figures skipped) is ignored; SIGKILL still ends
the process at once.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

_requested = threading.Event()


def _handler(signum, frame) -> None:
    if _requested.is_set():
        return  # a second signal while the first is handled: ignored, so nothing is half-written
    _requested.set()
    raise KeyboardInterrupt(signal.Signals(signum).name)


def requested() -> bool:
    """An interrupt arrived since the handlers were installed (or :func:`clear`)."""
    return _requested.is_set()


def clear() -> None:
    _requested.clear()


def raise_if_requested() -> None:
    """Raise ``KeyboardInterrupt`` when an interrupt arrived that a C library swallowed."""
    if _requested.is_set():
        raise KeyboardInterrupt("interrupt requested")


@contextmanager
def _handling(handler):
    """SIGINT and SIGTERM go to ``handler`` inside the block (the main thread only), then back to
    what they were; a request belongs to the block that saw it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    clear()
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        signal.signal(s, handler)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        clear()


def _record(signum, frame) -> None:
    _requested.set()


def signals_as_requests():
    """SIGINT and SIGTERM are only recorded inside the block (:func:`requested`), never raised.

    For code that waits on other threads or processes (a pool of workers): an exception raised
    inside the waiting machinery can leave its locks or pipes half-used, so the waiter polls
    :func:`requested` instead. Outside the main thread the block runs unchanged.
    """
    return _handling(_record)


def signals_as_interrupts():
    """SIGINT and SIGTERM raise ``KeyboardInterrupt`` (and are remembered) inside the block.

    Outside the main thread (where Python cannot install handlers) the block runs unchanged.
    """
    return _handling(_handler)
