"""Writing files so that nothing is ever left half-written, and where anadyn keeps its cache.

:func:`atomic_write` writes to a uniquely named temporary file in the target's folder and moves
it over the target with ``os.replace`` (atomic on POSIX and Windows): a reader sees the old
content or the new one, never a part, and two writers never share a temporary name.
:func:`atomic_write_many` does the same for a group of files: every temporary file is written
before the first one is moved, so an error while writing leaves all targets as they were.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from anadyn.errors import InputError


def default_cache_root() -> Path:
    """anadyn's cache folder: ``$ANADYN_CACHE_DIR``, else ``$XDG_CACHE_HOME/anadyn``, else
    ``~/.cache/anadyn`` (read at each call, so a changed environment is followed)."""
    if os.environ.get("ANADYN_CACHE_DIR"):
        return Path(os.environ["ANADYN_CACHE_DIR"]).expanduser()
    if os.environ.get("XDG_CACHE_HOME"):
        return Path(os.environ["XDG_CACHE_HOME"]).expanduser() / "anadyn"
    return Path.home() / ".cache" / "anadyn"


def _write_temp(path: Path, data: str | bytes) -> str:
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{path}: the folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
    except BaseException:
        _discard(tmp)
        raise
    return tmp


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def atomic_write(path, data: str | bytes) -> Path:
    """Write ``data`` (text is UTF-8 encoded) to ``path`` through a temporary file."""
    path = Path(path)
    tmp = _write_temp(path, data)
    try:
        os.replace(tmp, path)
    except BaseException:
        _discard(tmp)
        raise
    return path


def atomic_write_many(items) -> list[Path]:
    """Write every ``(path, data)`` pair: all temporaries first, then all moves."""
    done: list[tuple[str, Path]] = []
    try:
        for path, data in items:
            path = Path(path)
            done.append((_write_temp(path, data), path))
    except BaseException:
        for tmp, _ in done:
            _discard(tmp)
        raise
    for tmp, path in done:
        os.replace(tmp, path)
    return [p for _, p in done]
