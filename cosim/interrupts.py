"""Interrupts that survive the libraries which swallow them.

Python runs a signal handler in the main thread at the next bytecode, which may be Python code
that a C library called (CasADi's argument conversions, ipopt's callbacks). Such a library may
catch the KeyboardInterrupt the handler raises and go on, and the interrupt is lost: a batch
told to stop would run to its end. :func:`kept_interrupts` notes every SIGINT and SIGTERM whose
handler is a Python function while its block runs, and if the block then ends without that
interrupt, calls the handler once more, so its exception reaches the caller; also when the
block ends with another error (the swallowed interrupt may have made the library fail).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals kept: Ctrl-C and the SIGTERM a scheduler or ``kill`` sends."""

Handler = Callable[[int, Any], Any]


@contextlib.contextmanager
def kept_interrupts() -> Iterator[None]:
    """Run the block; a SIGINT/SIGTERM handled by a Python function during it is handled again
    after it if the block swallowed it, whether the block returned or raised another error.
    Outside the main thread (where no handler runs) it only runs the block."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[tuple[int, Handler]] = []
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    for s, handler in previous.items():
        if callable(handler):
            signal.signal(s, _noting(handler, caught))
    try:
        yield
    except KeyboardInterrupt:
        raise
    except Exception:
        _again(caught)  # the error the swallowed interrupt caused becomes the interrupt's context
        raise
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    _again(caught)


def _again(caught: list[tuple[int, Handler]]) -> None:
    """Handle the first noted signal once more (the handlers of interest raise)."""
    for signum, handler in caught[:1]:
        handler(signum, None)


def _noting(handler: Handler, caught: list[tuple[int, Handler]]) -> Handler:
    """A handler that records the signal, then calls ``handler`` (whose exception the running
    library may swallow)."""
    def note(signum: int, frame: Any) -> None:
        caught.append((signum, handler))
        handler(signum, frame)
    return note
