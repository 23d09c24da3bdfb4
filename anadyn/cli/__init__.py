"""The command line (a stable contract; see DESIGN.md and the README).

    anadyn list
    anadyn derive ROBOT [--form 1|2|3|all] [--latex FILE] [--python FILE] [--c DIR]
    anadyn eval ROBOT --q v1,v2,… [--dq …] [--ddq …] [--param NAME=VALUE …] [--json]
    anadyn ops ROBOT [--json]
    anadyn regressor ROBOT [--json] [--c DIR] [--python FILE] [--latex FILE]
    anadyn excite ROBOT --harmonics K --period T --out FILE [--samples S] [--seed S] [--json]
    anadyn verify ROBOT [--states N] [--seed S] [--param NAME=VALUE …] [--json]
    anadyn identify ROBOT DATA.csv [--method ols|wls|physical] [--out FILE] [--validate CSV]
    anadyn sweep [control] ROBOT --out DIR (--samples N | --runs N --perturb P) [--scheduler A]
    anadyn convert | audit | simulate …          anadyn --version        anadyn COMMAND -h

One module per command (:mod:`anadyn.cli.derive`, …), each defining ``command``; they share
the argument readers of :mod:`anadyn.cli.args` and nothing else.  Exit status: 0 done, 1 a
failed verification or audit, 2 a usage or input error (one line ``anadyn: error: …`` on
stderr), 3 an internal error (one line too; ``ANADYN_DEBUG=1`` shows the traceback), 130
interrupted.  Nothing heavy (SymPy, NumPy, Rich, …) is imported to build the app: the commands
import what they need when they run, so ``anadyn --help`` and ``anadyn list`` start fast.
"""
from __future__ import annotations

import importlib
import os
import sys
from typing import Optional, Sequence

import typer

from anadyn import __version__
from anadyn.errors import AnadynError

#: The commands in the order ``anadyn --help`` lists them; module ``anadyn.cli.<name>`` each.
COMMANDS = ("list", "derive", "eval", "ops", "regressor", "excite", "verify", "convert",
            "audit", "simulate", "identify", "sweep")

app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False,
                  context_settings={"help_option_names": ["-h", "--help"]},
                  help="Closed-form equations of motion of serial manipulators: write them out, "
                       "check them, evaluate and simulate them.")


@app.callback(invoke_without_command=True)
def _anadyn(ctx: typer.Context,
            version: bool = typer.Option(False, "--version", is_eager=True,
                                         help="print the version and exit")) -> None:
    if version:
        typer.echo(f"anadyn {__version__}")
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:         # bare `anadyn`: the help, and success
        typer.echo(ctx.get_help())
        raise typer.Exit(0)


for _name in COMMANDS:
    # importing anadyn.cli.list / anadyn.cli.eval binds those names in this module: the
    # built-ins list() and eval() are not used below
    app.command(_name)(importlib.import_module(f"anadyn.cli.{_name}").command)


def _error(message: str) -> None:
    """``anadyn: error: MESSAGE`` on stderr, on one line."""
    one_line = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    print(f"anadyn: error: {one_line}", file=sys.stderr, flush=True)


def _warning(message, category, filename, lineno, file=None, line=None) -> None:
    """``anadyn: warning: MESSAGE`` on stderr, on one line (the CLI's ``warnings.showwarning``)."""
    one_line = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    print(f"anadyn: warning: {one_line}", file=sys.stderr, flush=True)


def _silent(*args, **kw) -> None:
    """The ``warnings.showwarning`` of ``--quiet``: nothing."""


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line on ``argv`` (default ``sys.argv[1:]``); the exit status.

    Never raises and never prints a traceback: input errors (:class:`~anadyn.errors.AnadynError`,
    the parser's usage errors, files that cannot be read or written) print one line on stderr and
    give 2; a failed verification or audit gives 1; anything else (a bug) one line and 3, or the
    traceback with ``ANADYN_DEBUG=1``.  Python warnings print as one line
    ``anadyn: warning: …`` (none with ``-q``/``--quiet``).
    """
    import warnings

    args = sys.argv[1:] if argv is None else [str(a) for a in argv]
    quiet = any(a in ("-q", "--quiet") for a in args)          # "nothing on stderr but errors"
    shown, warnings.showwarning = warnings.showwarning, (_silent if quiet else _warning)
    try:
        return _main(argv)
    finally:
        warnings.showwarning = shown


def _main(argv: Optional[Sequence[str]]) -> int:
    """:func:`main` without the warning printer."""
    try:
        rc = app(args=None if argv is None else [str(a) for a in argv], prog_name="anadyn",
                 standalone_mode=False)
        return rc if isinstance(rc, int) else 0
    except typer.Exit as e:
        return e.exit_code
    except SystemExit as e:                     # the parser's answer to a closed stdout pipe
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except AnadynError as e:
        _error(str(e))
        return 2
    except typer.TyperException as e:           # usage errors of the parser (Typer's Click)
        msg = e.format_message()
        ctx = getattr(e, "ctx", None)
        if ctx is not None and getattr(ctx, "command_path", None):
            msg += f" (see '{ctx.command_path} -h')"
        _error(msg)
        return 2
    except (typer.Abort, KeyboardInterrupt):
        print("anadyn: interrupted", file=sys.stderr, flush=True)
        return 130
    except OSError as e:
        where = f"{e.filename}: " if e.filename else ""
        _error(f"{where}{e.strerror or e}")
        return 2
    except Exception as e:  # noqa: BLE001 - a bug: still one line, never a traceback
        if os.environ.get("ANADYN_DEBUG"):
            raise
        _error(f"internal error: {type(e).__name__}: {e} (ANADYN_DEBUG=1 shows the traceback)")
        return 3


def run() -> None:
    """Console-script entry point (``anadyn = "anadyn.cli:run"``)."""
    sys.exit(main())
