"""One writer per run file: an exclusive lock on ``<run file>.lock``, taken before anything.

``jamflow simulate``, ``prepare`` and ``ingest`` hold :class:`WriterLock` on the lock file next
to their ``--out`` for as long as they write, and take it before they touch the run file or its
LAMMPS work directory. A second writer of the same path, with or without ``--overwrite``, gets
:class:`RunLocked` naming the holder (its pid and host, as the holder wrote them into the lock
file) and touches nothing. The lock is ``flock(2)`` on the lock file: the kernel drops it when
its process dies, however it dies, so a killed writer never leaves a stale lock behind (the file
may stay; it is empty of meaning without the lock). Readers ask :func:`lock_holder` to tell "being
written by another process" from a broken file.

``flock`` is advisory and local: it keeps writers on one machine (or on a file system that
forwards it, as NFSv4 and Lustre with ``flock`` do) apart.
"""

from __future__ import annotations

import errno
import fcntl
import os
import socket
import time
from pathlib import Path


class RunLocked(ValueError):
    """Another process is writing the run file; the message names it."""


def lock_path(out: str | Path) -> Path:
    """The lock file of a run file: ``run.h5`` -> ``run.h5.lock``.

    Parameters
    ----------
    out : str or Path
        The run file.

    Returns
    -------
    Path
        Its lock file.
    """
    out = Path(out)
    return out.with_name(out.name + ".lock")


def _describe(text: str) -> str:
    """'pid 123 on host, since 2026-12-22 11:40:00 UTC' from the lock file's content."""
    info = dict(part.split("=", 1) for part in text.split() if "=" in part)
    if "pid" not in info:
        return "pid unknown"
    out = f"pid {info['pid']}"
    if info.get("host"):
        out += f" on {info['host']}"
    if info.get("since"):
        since = time.gmtime(float(info["since"]))
        out += f", since {time.strftime('%Y-%m-%d %H:%M:%S UTC', since)}"
    return out


class WriterLock:
    """The exclusive lock of one run file, as a context manager::

        with WriterLock("run.h5"):
            ...  # the only writer of run.h5 and run.lammps/

    Raises :class:`RunLocked` at once (never waits) when another process holds it.

    Parameters
    ----------
    out : str or Path
        The run file to lock.
    purpose : str
        What the holder does, written into the lock file (``"jamflow simulate"``).

    Raises
    ------
    RunLocked
        On :meth:`acquire` (or ``with``), if another process holds the lock.
    ValueError
        If the lock file or its folder cannot be created.
    """

    def __init__(self, out: str | Path, purpose: str = "writing"):
        self.out = Path(out)
        self.path = lock_path(self.out)
        self.purpose = purpose
        self._fd: int | None = None

    def acquire(self) -> WriterLock:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"{self.out}: cannot create its folder: {exc}") from None
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise ValueError(f"{self.out}: cannot create its lock file {self.path} "
                                 f"({exc.strerror}); is the folder writable?") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise
                raise RunLocked(
                    f"{self.out} is being written by another process "
                    f"({lock_holder(self.out) or 'pid unknown'}; lock file {self.path}); "
                    "nothing was touched: wait for it to finish, or stop it first"
                ) from None
            # the holder before us may have unlinked the file between our open and our flock:
            # then we hold a lock on a file nobody else can find, and must start again
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"pid={os.getpid()} host={socket.gethostname()} since={time.time():.0f} "
                     f"purpose={self.purpose}\n".encode())
        os.fsync(fd)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is None:
            return
        # unlink while still holding the lock, so that no process can lock this inode and
        # believe it owns the path (acquire checks the inode against the path)
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
        os.close(self._fd)  # releases the flock
        self._fd = None

    @property
    def held(self) -> bool:
        """This lock object holds the lock now."""
        return self._fd is not None

    def __enter__(self) -> WriterLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def lock_holder(out: str | Path) -> str | None:
    """Who holds the writer lock of ``out`` ("pid 123 on host, since ..."), or None when no
    process does. Never creates the lock file.

    Parameters
    ----------
    out : str or Path
        The run file.

    Returns
    -------
    str or None
        The holder's description.
    """
    path = lock_path(out)
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            try:
                text = os.read(fd, 4096).decode(errors="replace")
            except OSError:
                text = ""
            return _describe(text)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)
