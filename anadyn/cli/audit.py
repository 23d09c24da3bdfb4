"""``anadyn audit ROBOT FILE``: check hand-written equations against the derived ones.

    anadyn audit ROBOT FILE [--json] [--markdown OUT] [--seed S] [--base LINK --tip LINK]
                            [--gravity gx,gy,gz] [--cache-dir DIR | --no-cache]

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

from anadyn.cli import args
from anadyn.errors import InputError


def command(robot: str = args.ROBOT,
            file: Path = typer.Argument(..., metavar="FILE", show_default=False,
                                        help="the audit file (YAML)"),
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            markdown: Optional[Path] = typer.Option(None, "--markdown",
                                                    help="write a report page (Markdown)"),
            seed: int = typer.Option(0, "--seed", help="seed of the random states"),
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            cache_dir: Optional[Path] = args.CACHE_DIR, no_cache: bool = args.NO_CACHE,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """Check hand-written equations (H, h, G, g, Q) against the derived ones."""
    from anadyn.cli.progress import Progress
    from anadyn.audit import audit, render_json, render_markdown, render_text

    markdown = args.output_file(markdown, "--markdown")
    if not Path(file).exists():
        raise InputError(f"{file}: no such file")
    cache = args.use_cache(cache_dir, no_cache)
    model = args.load(robot, base, tip, gravity)
    with Progress.of(progress, quiet) as pr:
        with args.derived(model, cache_dir, cache=cache, progress=pr) as dyn:
            with pr.stage(f"auditing {file}"):
                rep = audit(dyn, str(file), seed=seed)
    if markdown is not None:
        args.write(markdown, render_markdown(rep), "--markdown")
    typer.echo(render_json(rep) if as_json else render_text(rep), nl=not as_json)
    if not rep.ok:
        raise typer.Exit(1)
