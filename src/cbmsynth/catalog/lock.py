"""A catalog lock: one sweep (or ``verify --repair``) writes a catalog at a time, and a crashed run
cannot leave it stuck.

The lock is ``<root>/lock.json`` holding the owner's host, pid, a random token and a heartbeat time
that the owner refreshes while it runs. On a local folder it is created atomically: the record is
written to ``lock.json.<token>.tmp`` and hard-linked to ``lock.json`` (``link`` fails if the name
exists, like ``O_EXCL``), so a reader never sees an empty or half-written lock. On object stores
it is a write followed by a read-back of the token (not race-free).

A lock is stale when it is unreadable, or when its owner is on this host and its process is gone
(its pid is free, or taken by a later process: the lock records the owner's start time, and a
process with the same pid and another start time is not the owner). A live owner on this host
keeps its lock however old its heartbeat: a suspended sweep (SIGSTOP, a laptop asleep) finds it
still held when it resumes. An owner on another host (a shared folder, an object store) cannot be
asked: its lock is stale once its heartbeat is older than ``STALE_AFTER_S``. A sweep refreshes the
heartbeat from a thread of its own (:meth:`CatalogLock.beating`) every ``HEARTBEAT_S``, so a task
longer than ``STALE_AFTER_S`` keeps the lock.

Taking a stale lock over is a compare-and-delete under a short-lived mutex,
``lock.json.takeover`` (itself created by link): the taker re-reads the lock and removes it only if
it still holds the bytes judged stale, then competes for ``lock.json`` like a fresh start. Of many
processes that find the same stale lock, one removes it and exactly one creates the new one; a lock
that changed meanwhile (a new owner, a heartbeat) is left alone.
"""

from __future__ import annotations

import json
import os
import socket
import threading
import time
import uuid

from ..errors import InputError
from .store import CatalogStore, is_local

LOCK = "lock.json"
TAKEOVER = "lock.json.takeover"
#: a takeover mutex older than this was left by a killed taker (the critical section is a read,
#: an unlink and a link)
TAKEOVER_STALE_S = 10.0
STALE_AFTER_S = 120.0
HEARTBEAT_S = 10.0


def _process_start(pid: int) -> str | None:
    """The process's start time (clock ticks since boot, Linux ``/proc/<pid>/stat`` field 22),
    which tells a live owner from a later process that reuses its pid; None where it cannot be
    read (no such process, no /proc)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
    except OSError:
        return None
    # the command name (field 2) is in parentheses and may hold spaces: count after its last ')'
    fields = stat[stat.rindex(b")") + 2 :].split()
    return fields[19].decode() if len(fields) > 19 else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class CatalogLock:
    """The write lock of one catalog (see the module docstring); a context manager that
    acquires it on entry and releases it on exit.

    Parameters
    ----------
    store : CatalogStore
        The catalog to lock.
    field : str
        The argument the catalog came from (default ``"catalog"``), named in the refusal.

    Attributes
    ----------
    store : CatalogStore
        The locked catalog.
    field : str
        The argument named in the refusal.
    token : str
        Random hex token identifying this lock holder in ``lock.json``.

    Raises
    ------
    InputError
        On entry, if another live sweep holds the lock (:meth:`acquire`).
    """

    def __init__(self, store: CatalogStore, field: str = "catalog"):
        self.store = store
        self.field = field  # the argument the catalog came from, for the refusal
        self.token = uuid.uuid4().hex
        self._last_beat = 0.0

    def _record(self) -> dict:
        return {
            "host": socket.gethostname(),
            "pid": os.getpid(),
            "started": _process_start(os.getpid()),
            "token": self.token,
            "heartbeat": time.time(),
        }

    def _read(self) -> dict | None:
        try:
            held = self.store.read_json(LOCK)
        except (FileNotFoundError, ValueError, OSError):
            return None
        return held if isinstance(held, dict) else None

    def _read_bytes(self) -> bytes | None:
        """The lock's bytes, or None if there is no lock."""
        try:
            with self.store.fs.open(self.store.path(LOCK), "rb") as f:
                return f.read()
        except FileNotFoundError:
            return None

    def _stale(self, held: dict | None) -> bool:
        if held is None:  # unreadable: not ours to trust (locks are never written partially)
            return True
        try:
            pid, beat = int(held.get("pid", -1)), float(held.get("heartbeat", 0))
        except (TypeError, ValueError):
            return True
        if held.get("host") == socket.gethostname():
            if not _alive(pid):
                return True
            started = held.get("started")
            if started is not None and _process_start(pid) is not None:
                return _process_start(pid) != started  # the owner itself, or a reused pid
        return time.time() - beat > STALE_AFTER_S

    def _link_new(self, name: str, data: bytes) -> bool:
        """Create ``name`` holding ``data`` at once: write a private temporary file, then link it
        to the name (fails if the name exists). False if the name exists."""
        path = self.store.path(name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        for _ in range(5):
            tmp = f"{path}.{uuid.uuid4().hex}.tmp"
            try:
                with open(tmp, "xb") as f:
                    f.write(data)
                os.link(tmp, path)
                return True
            except FileExistsError:
                return False
            except FileNotFoundError:
                # our temporary file was removed by a cleaner (a resume or a repair removes the
                # temporary files of interrupted writes): write it again
                continue
            finally:
                try:
                    os.unlink(tmp)
                except FileNotFoundError:
                    pass
        return False

    def _create(self) -> bool:
        data = json.dumps(self._record()).encode()
        if is_local(self.store.url):
            return self._link_new(LOCK, data)
        if self.store.exists(LOCK):
            return False
        self.store.write_bytes_atomic(LOCK, data)
        held = self._read()
        return held is not None and held.get("token") == self.token

    def _take_over(self, stale: bytes) -> bool | None:
        """Remove the lock if it still holds ``stale`` and try to create ours. True: ours; False:
        someone else holds it now; None: another process is taking over, look again."""
        if not is_local(self.store.url):
            self.store.remove(LOCK)
            return self._create()
        guard = self.store.path(TAKEOVER)
        if not self._link_new(TAKEOVER, self.token.encode()):
            try:  # a taker killed inside its microseconds-long critical section
                if time.time() - os.stat(guard).st_mtime > TAKEOVER_STALE_S:
                    os.unlink(guard)
            except FileNotFoundError:
                pass
            return None
        try:
            if self._read_bytes() == stale:  # still the lock judged stale: delete it
                try:
                    os.unlink(self.store.path(LOCK))
                except FileNotFoundError:
                    pass
            return self._create()
        finally:
            try:
                os.unlink(guard)
            except FileNotFoundError:
                pass

    def acquire(self) -> None:
        """Take the lock or raise InputError naming the running owner.

        A stale lock is taken over; tries for about 5 s while the lock changes hands.

        Raises
        ------
        InputError
            If a live owner holds the lock: names its pid, host and heartbeat age.
        """
        deadline = time.monotonic() + 5.0
        held = None
        while True:
            if self._create():
                return
            raw = self._read_bytes()
            if raw is None:  # released (or taken over) between our attempt and the read
                if time.monotonic() > deadline:
                    break
                continue
            try:
                held = json.loads(raw)
            except (ValueError, UnicodeDecodeError):
                held = None
            held = held if isinstance(held, dict) else None
            if not self._stale(held):
                break
            won = self._take_over(raw)
            if won:
                return
            if time.monotonic() > deadline:
                break
            if won is None:
                time.sleep(0.005)
        held = held or {}
        try:
            age = f"{time.time() - float(held.get('heartbeat', 0)):.0f}"
        except (TypeError, ValueError):
            age = "?"
        raise InputError(
            self.field,
            f"is being written by another sweep (pid {held.get('pid')} "
            f"on {held.get('host')}, alive {age} s ago); wait for it, or remove "
            f"{LOCK} if that run is gone",
            self.store.url,
        )

    def holds(self) -> bool:
        """Whether the lock on the store is still this one.

        Returns
        -------
        bool
            True if ``lock.json`` holds this lock's token.
        """
        held = self._read()
        return held is not None and held.get("token") == self.token

    def heartbeat(self) -> None:
        """Refresh the heartbeat (at most every HEARTBEAT_S).

        Does nothing once the lock is no longer this one (taken over as stale).
        """
        now = time.time()
        if now - self._last_beat >= HEARTBEAT_S:
            if not self.holds():  # taken over (judged stale): never overwrite the new owner's
                return
            self.store.write_bytes_atomic(LOCK, json.dumps(self._record()).encode())
            self._last_beat = now

    def beating(self, interval: float = HEARTBEAT_S) -> _Beating:
        """A context in which a daemon thread refreshes the heartbeat every ``interval`` s, while
        the lock is this one's (the owner's main thread may wait on one long task meanwhile).

        Parameters
        ----------
        interval : float
            Seconds between refreshes (default ``HEARTBEAT_S``).

        Returns
        -------
        context manager
            Starts the thread on entry, stops and joins it on exit.
        """
        return _Beating(self, interval)

    def release(self) -> None:
        """Remove the lock if it is still this one (never another owner's)."""
        held = self._read()
        if held is not None and held.get("token") == self.token:
            self.store.remove(LOCK)

    def __enter__(self):
        self.acquire()
        return self

    def __exit__(self, *exc):
        self.release()


class _Beating:
    """The heartbeat thread of :meth:`CatalogLock.beating`."""

    def __init__(self, lock: CatalogLock, interval: float):
        self.lock, self.interval = lock, float(interval)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="cbmsynth-lock-heartbeat",
                                        daemon=True)

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            try:
                if not self.lock.holds():  # taken over: never overwrite the new owner's lock
                    return
                self.lock.store.write_bytes_atomic(
                    LOCK, json.dumps(self.lock._record()).encode())
                self.lock._last_beat = time.time()
            except OSError:  # a failed refresh is retried at the next beat
                continue

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=5 * self.interval + 1)

