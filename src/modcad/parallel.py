"""Work on a second core: a function run in a forked child process while the caller goes on.

A forked child starts with the caller's memory (its designs, models and runs), so nothing is sent to it;
only the result comes back, pickled through a pipe. Used where two independent parts of one computation
each take seconds (a long behavior's statics and its collision sweep). Where forking is not available or
not safe (one core, no ``fork`` start method, or other threads running, as in the studio's server, whose
locks a child could inherit held), or when the child fails, the function simply runs in the caller when
its result is asked for, with the same result.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable
from typing import Any, Generic, TypeVar

T = TypeVar("T")
LOCK_WAIT = 5.0  # s: the longest a Shares counter waits for the other process


def cores() -> int:
    """How many cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def can_fork() -> bool:
    return cores() >= 2 and "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1


class Background(Generic[T]):
    """``work()`` started in a forked child now (when :func:`can_fork`); :meth:`result` waits for it."""

    def __init__(self, work: Callable[[], T]) -> None:
        self._work = work
        self._process: Any = None
        self._receive: Any = None
        if can_fork():
            context = multiprocessing.get_context("fork")
            receive, send = context.Pipe(duplex=False)
            process = context.Process(target=_child, args=(work, send), daemon=True)
            try:
                process.start()
            except OSError:  # no memory or no process left for a child: the work runs here when asked
                receive.close()
            else:
                self._process, self._receive = process, receive
            finally:
                send.close()

    @property
    def forked(self) -> bool:
        return self._process is not None

    def result(self) -> T:
        work = self._work
        if self._process is None:
            return work()
        try:
            ok, value = self._receive.recv()
        except (EOFError, OSError):  # the child died without a word
            ok, value = False, None
        finally:
            self.close()
        return value if ok else work()  # a failure is repeated here, where it raises as it should

    def close(self) -> None:
        """Stop the child if it is still running (the caller gave up on it) and release the pipe."""
        if self._process is None:
            return
        if self._process.is_alive():
            self._process.terminate()
        self._process.join()
        self._receive.close()
        self._process = None
        self._work = _gone  # type: ignore[assignment]


class Shares:
    """Items ``0 .. count - 1`` shared out between a caller and its :class:`Background` child as they go:
    one takes them from the front, the other from the back, until they meet, so neither waits for the
    other while work is left. Made before the child is forked (the counters are shared memory)."""

    def __init__(self, count: int) -> None:
        context = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else multiprocessing
        self._ends = context.RawArray("q", [0, count - 1])  # the next item from the front, from the back
        self._lock = context.Lock()

    def front(self) -> int | None:
        """The next item from the front, or None when none is left."""
        return self._take(0, 1)

    def back(self) -> int | None:
        """The next item from the back, or None when none is left."""
        return self._take(1, -1)

    def _take(self, end: int, step: int) -> int | None:
        # The lock is held for a few instructions; should it not come within LOCK_WAIT (the other process
        # died holding it), nothing is taken: whatever was not done is then done by the caller.
        if not self._lock.acquire(timeout=LOCK_WAIT):
            return None
        try:
            item = int(self._ends[end])
            if (item - self._ends[1 - end]) * step > 0:
                return None
            self._ends[end] = item + step
            return item
        finally:
            self._lock.release()


def _gone() -> Any:
    raise RuntimeError("the background work was closed before its result was asked for")


def _child(work: Callable[[], Any], send: Any) -> None:
    try:
        value = work()
    except BaseException:  # noqa: BLE001 - the parent runs the work again and sees the error itself
        send.send((False, None))
    else:
        send.send((True, value))
    finally:
        send.close()
