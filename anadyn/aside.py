"""A pure computation run in a second Python process while the caller goes on.

``Aside(task, payload)`` starts ``python -c "…anadyn.aside…"`` (the same interpreter, the same
anadyn: its folder first on the child's path), hands it the name of ``task`` — a function of
an anadyn module, bytes → bytes, that depends on nothing but its argument — and ``payload``,
and returns at once; :meth:`Aside.answer` waits for the child and returns ``task(payload)``
— or None where the child cannot give it (no second process allowed, a child that fails, is
killed or runs other anadyn code — the child checks :func:`anadyn.store.fingerprint`): the
caller then computes the task itself, the same bytes, only the wall time differs.  The child
reads nothing but the pipe from its parent and runs only functions of anadyn's own modules; it
is killed if the caller leaves before asking for the answer.

A child is started only where it can help: :func:`jobs` is at least 2, i.e. this process may
use two or more CPUs (``os.sched_getaffinity``) and ``$ANADYN_DERIVE_JOBS`` is not 1.  On one
CPU the child's start (an interpreter importing anadyn) would only be added to the task.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path
from typing import Callable

#: what the child runs (its one line of Python: no user text is ever evaluated)
_CHILD = "import anadyn.aside as a; a._serve()"
_MAGIC = b"anadyn-aside 1\n"


def jobs() -> int:
    """How many processes a derivation may use: ``$ANADYN_DERIVE_JOBS`` if set (a positive
    integer; anything else warns and gives 1), else the number of CPUs this process may run
    on, at most 2."""
    raw = os.environ.get("ANADYN_DERIVE_JOBS", "").strip()
    if raw:
        if raw.isdigit() and int(raw) > 0:
            return int(raw)
        import warnings

        warnings.warn(f"ANADYN_DERIVE_JOBS={raw!r} is not a positive integer: deriving in one "
                      "process", stacklevel=2)
        return 1
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        n = os.cpu_count() or 1
    return min(n, 2)


def _name(task: Callable) -> str:
    module, name = task.__module__, task.__qualname__
    if not module.startswith("anadyn.") or "." in name or "<" in name:
        raise ValueError(f"{module}.{name}: an aside runs a module-level function of anadyn")
    return f"{module}:{name}"


def _task(name: str) -> Callable:
    import importlib

    module, _, attr = name.partition(":")
    if not module.startswith("anadyn.") or not attr.isidentifier():
        raise ValueError(f"not a task of anadyn: {name!r}")
    return getattr(importlib.import_module(module), attr)


class Aside:
    """``task(payload)`` computed in a child process meanwhile (module docstring); a context
    manager that kills a child still running when the block is left."""

    def __init__(self, task: Callable[[bytes], bytes], payload: bytes, *,
                 start: bool | None = None):
        self.payload = payload
        self._proc: subprocess.Popen | None = None
        self._result: bytes | None = None
        if start if start is not None else jobs() >= 2:
            self._proc = _spawn(_name(task), payload)

    @property
    def started(self) -> bool:
        """Whether a child was started (whether or not it gives the result)."""
        return self._proc is not None

    def answer(self) -> bytes | None:
        """The child's answer, ``task(payload)``, once it has come; None where no child gives
        one (none started, or one that failed: the caller computes the task itself)."""
        if self._proc is not None:
            got = _answer(self._proc)
            self._proc = None
            self._result = got
        return self._result

    def close(self) -> None:
        """Kill the child if it still runs (its result is not needed any more)."""
        proc, self._proc = self._proc, None
        if proc is not None:
            _ended(proc)

    def __enter__(self) -> "Aside":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _spawn(name: str, payload: bytes) -> subprocess.Popen | None:
    """The child, its task and payload written to its standard input (None if it cannot be
    started)."""
    from anadyn.store import fingerprint

    root = str(Path(__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in [env.get("PYTHONPATH")] if p])
    head = b"%s%s\n%s\n%d\n" % (_MAGIC, fingerprint().encode(), name.encode(), len(payload))
    try:
        # -P: the child's path does not start with its working folder (another anadyn there
        # would fail the fingerprint anyway)
        proc = subprocess.Popen([sys.executable, "-P", "-c", _CHILD], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)
    except (OSError, ValueError):       # no interpreter to start (an embedded Python, …)
        return None
    # written by a thread: a payload longer than the pipe holds would otherwise wait for the
    # child to start reading it
    threading.Thread(target=_feed, args=(proc.stdin, head + payload), daemon=True).start()
    return proc


def _ended(proc: subprocess.Popen) -> None:
    """Kill ``proc`` and wait for it."""
    proc.kill()
    proc.stdout.close()
    proc.wait()


def _feed(pipe, data: bytes) -> None:
    try:
        pipe.write(data)
        pipe.close()
    except OSError:        # the child has gone (killed, or failed): its answer says so
        pass


def _answer(proc: subprocess.Popen) -> bytes | None:
    """The child's result: its whole standard output once it has exited with status 0 and
    answered ``_MAGIC``, the length and that many bytes; None otherwise."""
    with proc.stdout:
        out = proc.stdout.read()
    proc.wait()
    if proc.returncode != 0 or not out.startswith(_MAGIC):
        return None
    size, sep, data = out[len(_MAGIC):].partition(b"\n")
    if not sep or not size.isdigit() or int(size) != len(data):
        return None
    return data


def _serve() -> None:
    """The child: read the task from standard input, answer on standard output, exit 0 — or
    exit 1 without answering if anything is amiss (the parent computes the task itself)."""
    import warnings

    warnings.simplefilter("ignore")
    try:
        from anadyn.store import fingerprint

        stdin = sys.stdin.buffer
        if stdin.readline() != _MAGIC:
            raise ValueError("not an aside")
        if stdin.readline().rstrip(b"\n").decode() != fingerprint():
            raise ValueError("another anadyn")
        task = _task(stdin.readline().rstrip(b"\n").decode())
        size = int(stdin.readline())
        payload = stdin.read(size)
        if len(payload) != size:
            raise ValueError("a short payload")
        data = task(payload)
        sys.stdout.buffer.write(b"%s%d\n" % (_MAGIC, len(data)) + data)
        sys.stdout.buffer.flush()
    except BaseException:
        os._exit(1)
    os._exit(0)


def _digest(payload: bytes) -> bytes:
    """The SHA-256 of ``payload`` (hex): the smallest task, to check the channel itself."""
    import hashlib

    return hashlib.sha256(payload).hexdigest().encode()
