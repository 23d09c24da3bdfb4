"""Progress of long commands on stderr: the name of the stage being computed.

Three modes, chosen from ``--progress/--no-progress`` and ``--quiet`` by :meth:`Progress.of`:

* ``off`` — nothing (``--quiet``, ``--no-progress``, or stderr not a terminal by default);
* ``live`` — stderr is a terminal: a transient Rich spinner line naming the stage, shown once the
  first stage has run for ``delay`` seconds (at once with ``--progress``), erased when done;
* ``lines`` — ``--progress`` with stderr not a terminal (a log file, a pipe): one line
  ``anadyn: <stage> …`` as each stage starts.

Standard output is never touched, so it is byte-identical with and without progress.  Notes
(:meth:`Progress.note`, e.g. the cache summary) go to stderr in every mode but ``--quiet``.
"""
from __future__ import annotations

import sys
import threading
from contextlib import contextmanager
from typing import Iterator, Optional


class Progress:
    """Names the stage a command is in (see the module docstring); a context manager."""

    def __init__(self, mode: str = "off", *, quiet: bool = False, delay: float = 1.0):
        if mode not in ("off", "live", "lines"):
            raise ValueError(f"progress mode must be off, live or lines, not {mode!r}")
        self.mode = mode
        self.quiet = quiet
        self.delay = delay
        self._text = ""
        self._live = None
        self._timer: Optional[threading.Timer] = None
        self._lock = threading.Lock()
        self._closed = False

    @classmethod
    def of(cls, progress: Optional[bool], quiet: bool) -> "Progress":
        """The progress of a command run with ``--progress``/``--no-progress`` (None: neither)
        and ``--quiet``."""
        if quiet or progress is False:
            return cls("off", quiet=quiet)
        tty = sys.stderr.isatty()
        if progress is None:
            return cls("live" if tty else "off")
        return cls("live" if tty else "lines", delay=0.0)

    @property
    def live(self) -> bool:
        """Whether a terminal display is in use (a command's own bar may replace it)."""
        return self.mode == "live"

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @contextmanager
    def stage(self, text: str) -> Iterator[None]:
        """Name the stage ``text`` ("deriving telegin-fig3") while the block runs."""
        self._show(text)
        try:
            yield
        finally:
            self._show("")

    def note(self, text: str) -> None:
        """One line on stderr that stays (not with ``--quiet``)."""
        if self.quiet:
            return
        with self._lock:
            if self._live is not None:
                self._live.console.print(text, markup=False, highlight=False)
                return
        print(text, file=sys.stderr, flush=True)

    def close(self) -> None:
        """Erase the live line; nothing is shown after this (call before writing to stdout
        when stdout and stderr share a terminal)."""
        with self._lock:
            self._closed = True
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
            if self._live is not None:
                self._live.stop()
                self._live = None

    # -- the modes --------------------------------------------------------------------------------
    def _show(self, text: str) -> None:
        if self.mode == "off" or self._closed:
            return
        if self.mode == "lines":
            if text:
                print(f"anadyn: {text} …", file=sys.stderr, flush=True)
            return
        with self._lock:
            self._text = text
            if self._live is not None:
                self._live.update(self._spinner(text))
            elif text and self._timer is None:
                self._timer = threading.Timer(self.delay, self._start_live)
                self._timer.daemon = True
                self._timer.start()

    def _spinner(self, text: str):
        from rich.spinner import Spinner

        return Spinner("dots", text=text, style="cyan")

    def _start_live(self) -> None:
        from rich.console import Console
        from rich.live import Live

        with self._lock:
            if self._closed or self._live is not None:
                return
            live = Live(self._spinner(self._text), console=Console(stderr=True), transient=True,
                        refresh_per_second=10, redirect_stdout=False, redirect_stderr=False)
            live.start()
            self._live = live
