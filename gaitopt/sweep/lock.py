"""The writer's lock of a sweep store: one sweep writes into a directory at a time.

Two sweeps writing into one ``--out`` at once would each rewrite ``sweep.csv`` from the rows they had
read, and the rows of one would be lost. So a writer holds an exclusive ``fcntl.flock`` on
``OUT/sweep.lock`` from before it reads the store until its run ends. A second writer waits for it
(saying so on stderr once, with the holder's pid), then reads the store as the first left it: it
skips the points the first computed and adds its own, so both sweeps' rows end in the CSV. Ctrl-C
stops the wait (the lock is polled, so the interrupt is seen at once).

The kernel releases the lock when its holder dies, however it dies (``kill -9`` included): a lock
file left behind is not a held lock, and is never removed (removing it would let a second writer lock a
new file while a third still holds the old one). Readers (``gaitopt report``, ``plot-sweep``) take no
lock: every file of a store is replaced atomically, so a reader sees a consistent CSV.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from gaitopt.errors import InputError

LOCK_NAME = "sweep.lock"
#: seconds between two attempts to take a held lock
POLL_S = 0.2
_HELD: set[str] = set()  #: the lock files this process holds (real paths)


class StoreLock:
    """``with StoreLock(directory):`` holds the store's lock (waits for it); or :meth:`acquire` /
    :meth:`release`."""

    def __init__(self, directory, stream=None, poll_s: float = POLL_S) -> None:
        self.path = Path(directory) / LOCK_NAME
        self.stream, self.poll_s = stream, poll_s
        self.fd: int | None = None

    def acquire(self) -> "StoreLock":
        import fcntl

        from gaitopt import interrupt

        key = os.path.realpath(self.path)
        if key in _HELD:  # flock would make this process wait for itself
            raise InputError(f"sweep store {self.path.parent} is already open for writing in this process")
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0),
                         0o666)
        except OSError as e:
            raise InputError(f"cannot open the sweep store's lock {self.path}: {e.strerror or e}") from None
        try:
            said = False
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    if not said:
                        print(f"gaitopt: {self.path.parent} is being written by another sweep ({self._holder(fd)}); "
                              "waiting for it to finish (Ctrl-C to stop)", file=self.stream or sys.stderr, flush=True)
                        said = True
                    time.sleep(self.poll_s)
                    interrupt.check()
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except BaseException:
            os.close(fd)
            raise
        self.fd, self.key = fd, key
        _HELD.add(key)
        return self

    @staticmethod
    def _holder(fd: int) -> str:
        try:
            pid = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        except OSError:
            pid = ""
        return f"pid {pid}" if pid.isdigit() else "pid unknown"

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)  # closing the last descriptor releases the flock
            self.fd = None
            _HELD.discard(self.key)

    def __enter__(self) -> "StoreLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


__all__ = ["LOCK_NAME", "StoreLock"]
