"""``anadyn ops ROBOT``: operation counts of the generated functions (counted on the
straight-line C programs: multiplications, additions, divisions, trigonometric and other calls);
a function whose C compiles another program for 16 vector registers has a second row,
``<function> (16 registers)``.

    anadyn ops ROBOT [--json] [--cache-dir DIR | --no-cache] [--base L --tip L --gravity g]
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from anadyn.cli import args


#: the suffix of a program compiled for 16 vector registers (``Dynamics.narrow``)
NARROW = "(16 registers)"


def command(robot: str = args.ROBOT,
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            cache_dir: Optional[Path] = args.CACHE_DIR, no_cache: bool = args.NO_CACHE,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """Operation counts of the generated functions (counted on the straight-line code)."""
    from anadyn.cli.progress import Progress
    from anadyn.codegen.c_backend import programs
    from anadyn.symbolic.program import ops_table

    cache = args.use_cache(cache_dir, no_cache)
    model = args.load(robot, base, tip, gravity)
    with Progress.of(progress, quiet) as pr:
        with args.derived(model, cache_dir, cache=cache, progress=pr) as dyn:
            with pr.stage("counting the operations"):
                table = ops_table(programs(dyn))
                # the programs C compiles instead for 16 vector registers (x86 without AVX-512)
                table.update({f"{name} {NARROW}": o for name, o in ops_table(dyn.narrow).items()})
    if as_json:
        typer.echo(args.json_text(table))
        return
    w = max(len("function"), *map(len, table))
    typer.echo(f"{'function':{w}s} {'mul':>6s} {'add':>6s} {'div':>6s} {'trig':>6s} {'call':>6s}")
    for name, o in table.items():
        typer.echo(f"{name:{w}s} {o['mul']:6d} {o['add']:6d} {o['div']:6d} {o['trig']:6d} "
                   f"{o['call']:6d}")
