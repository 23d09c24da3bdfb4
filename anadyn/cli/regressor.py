"""``anadyn regressor ROBOT``: the joint-torque regressor τ = Y(q, q̇, q̈) θ and the base
parameters.

    anadyn regressor ROBOT [--json] [--c DIR] [--python FILE] [--latex FILE]
                           [--param NAME=VALUE …] [--base L --tip L --gravity g]

Prints the standard parameters θ (ten per body), the base parameters each with its combination
of standard ones, the rank and the operation count of the base regressor Y_base (N × rank);
``--json`` prints ``{"robot", "standard", "drives", "base": [{"name", "combination", "exact"}],
"rank", "ops"}`` ("drives": the drive parameters Ia<j>, Fv<j>, Fc<j> or Fcp<j>/Fcm<j> the model
declares, also the last entries of "standard").  ``--c`` writes
``anadyn_<name>_regressor.h/.c`` (the function
``<name>_regressor(q, dq, ddq, Y[, p])``, Y row-major), ``--python`` a NumPy module with
``regressor(q, dq, ddq, p)``, ``--latex`` the base parameters as a LaTeX document.  The base
parameters are found at the model's parameter values (``--param`` overrides its defaults).
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args


def command(robot: str = args.ROBOT,
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            c: Optional[Path] = typer.Option(None, "--c",
                                             help="write anadyn_<name>_regressor.h/.c here"),
            python: Optional[Path] = typer.Option(None, "--python",
                                                  help="write the base regressor as a NumPy "
                                                       "module"),
            latex: Optional[Path] = typer.Option(None, "--latex",
                                                 help="write the base parameters as LaTeX"),
            param: Optional[List[str]] = args.PARAM,
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """The joint-torque regressor and the base parameters (their combinations, the rank)."""
    import numpy as np

    from anadyn.cli.progress import Progress
    from anadyn.codegen.regressor import render_latex
    from anadyn.dynamics.regressor import regressor
    from anadyn.numeric.regressor import base_parameters
    from anadyn.symbolic.program import build

    python = args.output_file(python, "--python")
    latex = args.output_file(latex, "--latex")
    c = args.output_folder(c, "--c")
    model = args.load(robot, base, tip, gravity)
    values = args.params(model, param)
    with Progress.of(progress, quiet) as pr:
        with pr.stage("the regressor"):
            reg = regressor(model)
        with pr.stage("the base parameters"):
            bp = base_parameters(reg, values)
        with pr.stage("the base regressor's program"):
            prog = build(reg, bp.function())
        if python is not None:
            with pr.stage(f"writing the NumPy module {python}"):
                from anadyn.codegen.numpy_backend import render as render_py

                p = np.array([bp.at[str(s)] for s in reg.params], dtype=float)
                args.write(python, render_py(reg, title=f"{model.title}: base regressor",
                                             p_default=p, programs=[prog]), "--python")
        if c is not None:
            with pr.stage(f"writing the C code into {c}"):
                from anadyn.codegen.c_backend import c_name, write as write_c

                write_c(reg, c, [prog], stem=f"anadyn_{c_name(model.name)}_regressor")
        if latex is not None:
            with pr.stage(f"writing the LaTeX document {latex}"):
                args.write(latex, render_latex(bp), "--latex")
    ops = prog.ops.as_dict()
    if as_json:
        typer.echo(args.json_text({
            "robot": model.name, "standard": list(reg.names), "drives": list(reg.drives),
            "base": [{"name": b.name, "combination": str(b.combination), "exact": b.exact}
                     for b in bp.parameters],
            "rank": bp.rank, "ops": ops}))
        return
    drives = (f" + {len(reg.drives)} drive parameters (armature Ia, viscous Fv, Coulomb Fc or "
              f"Fcp/Fcm per joint)") if reg.drives else ""
    typer.echo(f"{model.name}: {len(reg.names)} standard parameters (m, mx, my, mz, XX, XY, XZ, "
               f"YY, YZ, ZZ per body, about the pole, tensor entries{drives}), rank {bp.rank}")
    typer.echo("standard: " + " ".join(reg.names))
    typer.echo(f"base parameters ({bp.rank}; tau = Y_base(q, dq, ddq) theta_base):")
    width = max(len(b.name) for b in bp.parameters) if bp.parameters else 0
    for b in bp.parameters:
        typer.echo(f"  {b.name:{width}s} = {b.combination}"
                   + ("" if b.exact else "   (numeric coefficients)"))
    typer.echo(f"base regressor ({model.N} x {bp.rank}): {ops['mul']} mul, {ops['add']} add, "
               f"{ops['div']} div, {ops['trig']} trig, {ops['call']} call")
