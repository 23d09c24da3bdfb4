"""Each command derives exactly once, and a second run of the same robot derives (and
compiles) not at all: the sealed result and its compiled C come from the store."""
import shutil
import subprocess

import pytest

import anadyn.derivation as dv
from anadyn.cli import main

FIG3 = "telegin-fig3"
Q = "0.1,0.2,0.3,0.4"
COMMANDS = {
    "derive": ["derive", FIG3, "--form", "2"],
    "eval": ["eval", FIG3, "--q", Q, "--dq", Q, "--energy", "--reactions", "--json"],
    "ops": ["ops", FIG3, "--json"],
    "verify": ["verify", FIG3, "--states", "3", "--json"],
    "simulate": ["simulate", FIG3, "--duration", "0.05", "--samples", "5",
                 "--integrator", "dop853", "--json"],
    "audit": ["audit", FIG3, "examples/telegin2022/fig3.yaml", "--json"],
}


@pytest.fixture()
def counted(monkeypatch, tmp_path):
    """A fresh cache folder, and the number of fresh derivations made so far."""
    monkeypatch.setenv("ANADYN_CACHE_DIR", str(tmp_path / "cache"))
    calls = []
    real = dv._derive
    monkeypatch.setattr(dv, "_derive", lambda *a, **k: calls.append(a[0].name) or real(*a, **k))
    return calls


def _run(argv, capsys, tmp_path):
    if argv[0] == "simulate":
        argv = argv + ["--out", str(tmp_path / "sim")]
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out


@pytest.mark.parametrize("command", list(COMMANDS))
def test_one_derivation_then_none(command, counted, capsys, tmp_path, monkeypatch):
    rc, out = _run(COMMANDS[command], capsys, tmp_path)
    assert rc in (0, 1), out.err                   # audit of the printed paper may report errors
    assert counted == [FIG3], counted              # exactly one derivation
    if command == "eval" and shutil.which("cc"):
        real_run = subprocess.run
        monkeypatch.setattr(subprocess, "run", lambda *a, **k: pytest.fail("compiled again")
                            if a and a[0] and "cc" in str(a[0][0]) else real_run(*a, **k))
    rc2, out2 = _run(COMMANDS[command], capsys, tmp_path)
    assert rc2 == rc
    assert counted == [FIG3], f"{command} derived again"
    if command != "simulate":                      # (simulate writes files, prints a summary)
        assert out2.out == out.out                 # the kept result gives the same output


def test_no_cache_derives_every_time(counted, capsys):
    for _ in range(2):
        assert main(["ops", FIG3, "--json", "--no-cache"]) == 0
    assert counted == [FIG3, FIG3]
