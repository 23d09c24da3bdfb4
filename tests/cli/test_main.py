"""The app itself (anadyn.cli): --version, help everywhere, exit statuses, and a fast start-up
that imports nothing heavy."""
import re

import pytest

import anadyn
from anadyn.cli import COMMANDS, main
from tests.cli import run

HEAVY = ("sympy", "symengine", "numpy", "scipy", "matplotlib", "rich", "jinja2")


def test_version():
    rc, out, err = run("--version")
    assert rc == 0 and out == f"anadyn {anadyn.__version__}\n" and err == ""


def test_bare_anadyn_prints_help_and_succeeds():
    rc, out, err = run()
    assert rc == 0, err
    assert out.startswith("Usage: anadyn ") and "Commands:" in out
    for name in COMMANDS:
        assert re.search(rf"^\s+{name}\s", out, re.M), name


@pytest.mark.parametrize("flag", ["-h", "--help"])
def test_help_flags_everywhere(flag, capsys):
    assert main([flag]) == 0
    assert capsys.readouterr().out.startswith("Usage: anadyn [OPTIONS] COMMAND")
    for name in COMMANDS:
        assert main([name, flag]) == 0, name
        out = capsys.readouterr().out
        assert out.startswith(f"Usage: anadyn {name} "), out[:80]
        assert "-h, --help" in out


def test_usage_errors_are_one_line_exit_2(capsys):
    for argv in (["nosuch"], ["derive"], ["verify", "telegin-fig1", "--states", "x"],
                 ["eval", "telegin-fig1"]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("anadyn: error: ") and err.count("\n") == 1, err


def test_an_internal_error_is_one_line_not_a_traceback(monkeypatch, capsys):
    """A bug still gives one line (exit 3), never a traceback."""
    import anadyn.cli.args as args

    def broken(*a, **k):
        raise ZeroDivisionError("division by zero")

    monkeypatch.delenv("ANADYN_DEBUG", raising=False)
    monkeypatch.setattr(args, "load", broken)
    assert main(["ops", "telegin-fig1"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("anadyn: error: internal error: ZeroDivisionError")


def test_argv_may_hold_paths(tmp_path, capsys):
    assert main(["convert", "telegin-fig1", "--out", tmp_path / "fig1.yaml"]) == 0
    assert "\nname: telegin-fig1\n" in (tmp_path / "fig1.yaml").read_text()


def imported(*args) -> set[str]:
    """The modules `python -X importtime -m anadyn.cli ARGS` imports (top-level names)."""
    rc, out, err = run(*args, flags=("-X", "importtime"))
    assert rc == 0, err
    names = set()
    for line in err.splitlines():
        if line.startswith("import time:") and line.count("|") == 2:
            names.add(line.rsplit("|", 1)[1].strip().split(".")[0])
    assert "anadyn" in names and "typer" in names      # the parse saw the imports
    return names


@pytest.mark.parametrize("args", [("--help",), ("list",), ("derive", "-h")])
def test_help_and_list_import_nothing_heavy(args):
    """Start-up: the app is built and `list`/help answered without SymPy, SymEngine, NumPy,
    SciPy, matplotlib, Rich or Jinja2 (a structural check of the import graph, not a timing)."""
    heavy = imported(*args) & set(HEAVY)
    assert not heavy, f"anadyn {' '.join(args)} imports {sorted(heavy)}"


@pytest.mark.parametrize("args,needle", [
    (["eval", "telegin-fig3", "--q", "1,2"], "--q expects 4"),
    (["eval", "telegin-fig3", "--q", "1,2,x,4"], "not a number"),
    (["eval", "telegin-fig3", "--q", "0,0,0,0", "--param", "nosuch=1"], "no parameter"),
    (["derive", "no-such-robot"], "unknown robot"),
    (["derive", "missing.yaml"], "no such file"),
    (["derive", "telegin-fig1", "--form", "5"], "--form"),
])
def test_bad_command_line(args, needle):
    rc, out, err = run(*args)
    assert rc == 2 and "Traceback" not in err and needle in err, err


def test_unknown_option_is_a_usage_error():
    rc, out, err = run("verify", "telegin-fig1", "--no-such-option")
    assert rc == 2 and "Traceback" not in err and "no-such-option" in err
