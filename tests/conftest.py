"""Shared test fixtures.

* Every test run gets its own cache folder (``ANADYN_CACHE_DIR``), removed when the run ends:
  nothing is read from or written to the user's ``~/.cache/anadyn``, and command-line tests run
  in subprocesses reuse the sealed derivations of earlier ones through it.  Under pytest-xdist
  (``make test`` runs ``-n auto``) the workers share the folder: the controller makes it before
  it starts them (they inherit ``_ANADYN_TEST_CACHE``), and the store writes each entry whole
  (a rename), so a worker reads either nothing or another's complete entry.
* :func:`derived` is the session-wide cache of derivations: a sealed result is immutable, so one
  derivation of a built-in robot serves every test that only reads it.  Tests that count or
  time derivations call :func:`anadyn.derivation.derive` themselves.
* :func:`check_golden` compares generated text with a golden file; a missing golden file fails
  unless ``ANADYN_UPDATE_GOLDEN=1`` (which rewrites them all).
"""
import functools
import os
import shutil
import tempfile
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden"
_OWNER = "_ANADYN_TEST_CACHE" not in os.environ       # the process that made the folder
if _OWNER:
    os.environ["_ANADYN_TEST_CACHE"] = tempfile.mkdtemp(prefix="anadyn-test-cache-")
_SESSION_CACHE = os.environ["_ANADYN_TEST_CACHE"]
os.environ["ANADYN_CACHE_DIR"] = _SESSION_CACHE


def pytest_sessionfinish(session):
    """The run's cache folder removed by the process that made it (the controller under xdist,
    after every worker has finished)."""
    if _OWNER and not hasattr(session.config, "workerinput"):
        shutil.rmtree(_SESSION_CACHE, ignore_errors=True)


@functools.lru_cache(maxsize=None)
def derived(name: str):
    """The sealed derivation of the built-in robot ``name``, derived at most once per worker:
    kept in the run's cache folder, so an xdist worker that asks after another has kept it, and
    the command-line tests' subprocesses, read it instead of deriving it again (a read result
    is the fresh one, node for node: :func:`anadyn.derivation._relaid`)."""
    from anadyn import load
    from anadyn.derivation import derive

    return derive(load(name), cache=_SESSION_CACHE)


def derived_model(model):
    """The sealed derivation of ``model`` (a Model), through the run's cache folder like
    :func:`derived`: a test robot that tests of several workers only read."""
    from anadyn.derivation import derive

    return derive(model, cache=_SESSION_CACHE)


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
