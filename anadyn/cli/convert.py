"""``anadyn convert ROBOT``: write any robot out as the YAML formal description or as URDF.

    anadyn convert ROBOT [--to yaml|urdf] [--out FILE] [--base LINK --tip LINK]
                         [--gravity gx,gy,gz]

ROBOT is a built-in name or a path (.yaml formal description or DH table, .urdf).  The output
goes to FILE, or to standard output.  ``--base``/``--tip`` choose the chain of a URDF tree;
``--gravity`` replaces the gravity vector (base frame; a URDF's default is 0,0,-9.81).  The YAML
is what anadyn understood (every body frame parallel to the base frame at q = 0, inertia about
the mass centre); it loads back into the same model.  See :mod:`anadyn.model.io.export`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from anadyn.cli import args
from anadyn.errors import InputError


def command(robot: str = args.ROBOT,
            to: str = typer.Option("yaml", "--to", help="yaml (formal description) or urdf"),
            out: Optional[Path] = typer.Option(None, "--out", help="write to FILE"),
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY) -> None:
    """Write the robot as the YAML formal description (default) or as URDF."""
    from anadyn.model.io.export import model_to_urdf, model_to_yaml

    fmt = to.lower().lstrip(".")
    if fmt not in ("yaml", "yml", "urdf"):
        raise InputError(f"--to expects yaml or urdf, got '{to}'")
    out = args.output_file(out, "--out")
    model = args.load(robot, base, tip, gravity)
    text = model_to_urdf(model) if fmt == "urdf" else model_to_yaml(model)
    if out is None:
        typer.echo(text, nl=False)
    else:
        args.write(out, text, "--out")
