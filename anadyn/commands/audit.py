"""``anadyn audit ROBOT FILE``: check hand-written equations against the derived ones.

    anadyn audit ROBOT FILE [--json] [--markdown OUT] [--seed S] [--base LINK --tip LINK]
                            [--gravity gx,gy,gz]

FILE is an audit file (YAML; :mod:`anadyn.audit.file` describes it): entries of H, h, G, the
gyroscopic forces g or whole driving forces Q, written in anadyn's symbols or in the paper's
notation.  Each entry is compared symbolically and numerically with the derivation; the report
says per entry whether it is right, and for a wrong one gives derived − hand in closed form.
Text by default, one JSON object with ``--json``; ``--markdown OUT`` also writes a report page.
Exit status: 0 when every entry is right, 1 when one is wrong, 2 for bad input (an unknown
symbol names the file, the entry and the symbol).
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from anadyn.errors import InputError


def run_audit(robot: str, file: str, seed: int = 0, base=None, tip=None, gravity=None):
    """The :class:`~anadyn.audit.check.Report` of ``anadyn audit ROBOT FILE``."""
    from anadyn.audit import audit
    from anadyn.derivation import derive
    from anadyn.model.library import load_robot

    if not Path(file).exists():
        raise InputError(f"{file}: no such file")
    model = load_robot(robot, base=base, tip=tip, gravity=gravity)
    return audit(derive(model), file, seed=seed)


def register(app: typer.Typer) -> None:
    @app.command("audit")
    def audit_cmd(robot: str, file: str,
                  as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
                  markdown: Optional[Path] = typer.Option(None, "--markdown",
                                                          help="write a report page (Markdown)"),
                  seed: int = typer.Option(0, "--seed", help="seed of the random states"),
                  base: Optional[str] = typer.Option(None, "--base",
                                                     help="URDF: the base link of the chain"),
                  tip: Optional[str] = typer.Option(None, "--tip",
                                                    help="URDF: the last link of the chain"),
                  gravity: Optional[str] = typer.Option(None, "--gravity",
                                                        help="gx,gy,gz in the base frame")):
        """Check hand-written equations (H, h, G, g, Q) against the derived ones."""
        from anadyn.audit import render_json, render_markdown, render_text
        from anadyn.files import atomic_write

        if markdown is not None and not Path(markdown).parent.exists():
            raise InputError(f"{markdown}: the folder {Path(markdown).parent} does not exist")
        rep = run_audit(robot, file, seed, base, tip, gravity)
        if markdown is not None:
            atomic_write(markdown, render_markdown(rep))
        typer.echo(render_json(rep) if as_json else render_text(rep), nl=not as_json)
        if not rep.ok:
            # (cli.main discards the return code of the app, so no typer.Exit here)
            raise SystemExit(1)
