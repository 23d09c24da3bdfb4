"""Shared test fixtures.

* Every test session gets its own cache folder (``ANADYN_CACHE_DIR``): nothing is read from or
  written to the user's ``~/.cache/anadyn``, and command-line tests run in subprocesses reuse
  the sealed derivations of earlier ones through it.
* :func:`derived` is the session-wide cache of derivations: a sealed result is immutable, so one
  derivation of a built-in robot serves every test that only reads it.  Tests that count or
  time derivations call :func:`anadyn.derivation.derive` themselves.
* :func:`check_golden` compares generated text with a golden file; a missing golden file fails
  unless ``ANADYN_UPDATE_GOLDEN=1`` (which rewrites them all).
"""
import functools
import os
import tempfile
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden"
_SESSION_CACHE = tempfile.mkdtemp(prefix="anadyn-test-cache-")
os.environ["ANADYN_CACHE_DIR"] = _SESSION_CACHE


@functools.lru_cache(maxsize=None)
def derived(name: str):
    """The sealed derivation of the built-in robot ``name``, derived once per session."""
    from anadyn import load
    from anadyn.derivation import derive

    return derive(load(name))


@pytest.fixture(scope="session")
def derive_once():
    """:func:`derived` as a fixture."""
    return derived


def check_golden(path: Path, text: str) -> None:
    """``text`` must equal the golden file ``path`` (``ANADYN_UPDATE_GOLDEN=1`` accepts it)."""
    path = Path(path)
    if os.environ.get("ANADYN_UPDATE_GOLDEN") == "1":
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        return
    assert path.exists(), f"{path} is missing: ANADYN_UPDATE_GOLDEN=1 writes it"
    assert path.read_text() == text, f"{path} changed; ANADYN_UPDATE_GOLDEN=1 to accept"
