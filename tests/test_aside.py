"""The second process of a derivation (anadyn.aside): its answer is the task's own, computed in
the child, or none at all (the caller then computes it) — never a different result."""
import hashlib
import threading

import pytest

import anadyn.aside as aside
from anadyn.aside import Aside, jobs


def test_the_child_answers_with_the_tasks_result():
    a = Aside(aside._digest, b"payload", start=True)
    assert a.started
    assert a.answer() == hashlib.sha256(b"payload").hexdigest().encode()
    assert a.answer() == hashlib.sha256(b"payload").hexdigest().encode()    # kept


def test_a_long_payload_does_not_wait_for_the_child(monkeypatch):
    # longer than a pipe holds (64 KiB), to a child that never reads it: written by a thread,
    # so the constructor returns (a write of its own would wait for ever)
    monkeypatch.setattr(aside, "_CHILD", "import time; time.sleep(60)")
    made = []
    data = bytes(range(256)) * 4096
    th = threading.Thread(target=lambda: made.append(Aside(aside._digest, data, start=True)),
                          daemon=True)
    th.start()
    th.join(60)
    assert made, "the constructor waited for the child to read its payload"
    made[0].close()


def test_a_long_payload_reaches_the_child_whole():
    data = bytes(range(256)) * 4096 + b"end"
    assert Aside(aside._digest, data, start=True).answer() == \
        hashlib.sha256(data).hexdigest().encode()


@pytest.mark.parametrize("child", [
    "import sys; sys.exit(3)",                                         # fails
    "import sys; sys.stdout.buffer.write(b'anadyn-aside 1\\n9\\nabc')",  # a short answer
    "import sys; sys.stdout.buffer.write(b'something else')",          # not an answer
])
def test_a_child_that_does_not_answer_leaves_the_task_to_the_parent(monkeypatch, child):
    monkeypatch.setattr(aside, "_CHILD", child)
    a = Aside(aside._digest, b"x", start=True)
    assert a.started and a.answer() is None
    assert Aside(aside._digest, b"x", start=False).answer() is None


def test_a_child_of_other_anadyn_code_does_not_answer(monkeypatch):
    # the parent announces another fingerprint: the child refuses (exit 1), no answer
    import anadyn.store as store

    monkeypatch.setattr(store, "fingerprint", lambda: "0" * 64)
    a = Aside(aside._digest, b"y", start=True)
    assert a.started and a.answer() is None


def test_leaving_the_block_kills_a_running_child(monkeypatch):
    monkeypatch.setattr(aside, "_CHILD", "import time; time.sleep(60)")
    with Aside(aside._digest, b"z", start=True) as a:
        proc = a._proc
    assert proc.returncode is not None        # killed and waited for, not left running


def test_jobs_follows_the_environment(monkeypatch):
    monkeypatch.setenv("ANADYN_DERIVE_JOBS", "1")
    assert jobs() == 1 and not Aside(aside._digest, b"").started
    monkeypatch.setenv("ANADYN_DERIVE_JOBS", "3")
    assert jobs() == 3
    for bad in ("many", "0", "-2"):
        monkeypatch.setenv("ANADYN_DERIVE_JOBS", bad)
        with pytest.warns(UserWarning, match="not a positive integer"):
            assert jobs() == 1
    monkeypatch.delenv("ANADYN_DERIVE_JOBS")
    assert 1 <= jobs() <= 2


def test_only_anadyns_module_level_functions_are_tasks():
    with pytest.raises(ValueError, match="module-level function of anadyn"):
        Aside(hashlib.sha256, b"", start=True)
    with pytest.raises(ValueError, match="module-level function of anadyn"):
        Aside(lambda p: p, b"", start=True)
    with pytest.raises(ValueError, match="not a task of anadyn"):
        aside._task("os:system")
    with pytest.raises(ValueError, match="not a task of anadyn"):
        aside._task("anadyn.aside:_serve()")
