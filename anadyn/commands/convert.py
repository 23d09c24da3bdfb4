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

from anadyn.errors import InputError


def convert_text(robot: str, to: str = "yaml", base: Optional[str] = None,
                 tip: Optional[str] = None, gravity: Optional[str] = None) -> str:
    """The text ``anadyn convert`` writes (see the module docstring)."""
    from anadyn.model.io.export import model_to_urdf, model_to_yaml
    from anadyn.model.library import load_robot

    fmt = to.lower().lstrip(".")
    if fmt not in ("yaml", "yml", "urdf"):
        raise InputError(f"--to expects yaml or urdf, got '{to}'")
    model = load_robot(robot, base=base, tip=tip, gravity=gravity)
    if fmt == "urdf":
        return model_to_urdf(model)
    return model_to_yaml(model)


def register(app: typer.Typer) -> None:
    @app.command()
    def convert(robot: str,
                to: str = typer.Option("yaml", "--to", help="yaml (formal description) or urdf"),
                out: Optional[Path] = typer.Option(None, "--out", help="write to FILE"),
                base: Optional[str] = typer.Option(None, "--base",
                                                   help="URDF: the base link of the chain"),
                tip: Optional[str] = typer.Option(None, "--tip",
                                                  help="URDF: the last link of the chain"),
                gravity: Optional[str] = typer.Option(None, "--gravity",
                                                      help="gx,gy,gz in the base frame")):
        """Write the robot as the YAML formal description (default) or as URDF."""
        text = convert_text(robot, to, base, tip, gravity)
        if out is None:
            typer.echo(text, nl=False)
            return
        out = Path(out)
        if not out.parent.exists():
            raise InputError(f"{out}: the folder {out.parent} does not exist")
        tmp = out.with_name(out.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(out)
