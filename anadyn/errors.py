"""Errors a user can act on.

Every error raised for bad input names where the problem is: the file, the body (by index and
name) and the field, then what was expected.  The command line prints ``str(err)`` on one line
and exits with status 2.
"""
from __future__ import annotations


class AnadynError(Exception):
    """Base class of every error anadyn reports to a user (exit status 2 at the command line)."""


class InputError(AnadynError, ValueError):
    """A description, parameter or command-line value that cannot be used.

    ``source`` is the file (or ``<string>``), ``body`` a 1-based body index or None, ``field`` a
    dotted field path such as ``joint.axis``.
    """

    def __init__(self, message: str, *, source: str | None = None, body: int | None = None,
                 body_name: str | None = None, field: str | None = None):
        self.message = message
        self.source = source
        self.body = body
        self.body_name = body_name
        self.field = field
        super().__init__(self._format())

    def _format(self) -> str:
        where = []
        if self.source:
            where.append(self.source)
        if self.body is not None:
            b = f"body {self.body}"
            if self.body_name:
                b += f" ({self.body_name})"
            where.append(b)
        if self.field:
            where.append(f"field '{self.field}'")
        prefix = ": ".join(where)
        return f"{prefix}: {self.message}" if prefix else self.message
