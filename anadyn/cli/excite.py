"""``anadyn excite ROBOT``: an excitation trajectory for identification — a periodic finite
Fourier series per joint, starting at rest, optimised for the condition number of the stacked
base regressor within the joint limits (:mod:`anadyn.numeric.excite`).

    anadyn excite ROBOT --harmonics K --period T --out traj.csv [--samples S] [--seed S]
                        [--restarts R] [--json] [--param NAME=VALUE …] [--base L --tip L]

Writes ``t,q1..qN,dq1..dqN,ddq1..ddqN`` (S samples over one period) to ``--out``; prints the
condition number, or with ``--json`` ``{"condition", "initial_condition", "harmonics", "period",
"samples", "coefficients": {"q0", "a", "b"}, "limits": {"q", "dq"}, "limits_ok"}``.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args


def command(robot: str = args.ROBOT,
            harmonics: int = typer.Option(..., "--harmonics", "-K",
                                          help="K, the harmonics per joint (at least 2)"),
            period: float = typer.Option(..., "--period", "-T", help="T, the period in s"),
            out: Path = typer.Option(..., "--out", help="the CSV file to write"),
            samples: int = typer.Option(100, "--samples",
                                        help="S, samples over one period (CSV rows)"),
            seed: int = typer.Option(0, "--seed", help="seed of the random starting points"),
            restarts: int = typer.Option(3, "--restarts", help="optimisations from random starts"),
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            param: Optional[List[str]] = args.PARAM,
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """An excitation trajectory: Fourier series optimised for cond(Y_base), within limits."""
    from anadyn.errors import InputError

    args.at_least(harmonics, 2, "--harmonics")
    args.positive(period, "--period")
    args.at_least(restarts, 1, "--restarts")
    out = args.output_file(out, "--out")
    model = args.load(robot, base, tip, gravity)
    values = args.params(model, param)

    from anadyn.cli.progress import Progress
    from anadyn.dynamics.regressor import regressor
    from anadyn.numeric.excite import csv_text, excite
    from anadyn.numeric.regressor import base_parameters

    with Progress.of(progress, quiet) as pr:
        with pr.stage("the regressor"):
            reg = regressor(model)
        with pr.stage("the base parameters"):
            bp = base_parameters(reg, values)
        smallest = max(2 * harmonics + 1, -(-bp.rank // model.N))
        if samples < smallest:
            raise InputError(f"--samples must be at least {smallest} (2K + 1, and S·N ≥ the "
                             f"{bp.rank} base parameters), got {samples}")
        with pr.stage("optimising the trajectory"):
            ex = excite(bp, harmonics, period, samples, seed=seed, restarts=restarts)
        args.write(out, csv_text(ex), "--out")
    s = ex.series
    lo, hi, vmax = ex.limits
    if as_json:
        typer.echo(args.json_text({
            "robot": model.name, "condition": args.finite_or_null(ex.condition),
            "initial_condition": args.finite_or_null(ex.initial), "harmonics": harmonics,
            "period": period, "samples": samples,
            "coefficients": {"q0": s.q0.tolist(), "a": s.a.tolist(), "b": s.b.tolist()},
            "limits": {"q": [[float(a), float(b)] for a, b in zip(lo, hi)],
                       "dq": [float(v) for v in vmax]},
            "limits_ok": ex.limits_ok}))
        return
    typer.echo(f"{model.name}: K = {harmonics}, T = {period:g} s, {samples} samples, "
               f"{bp.rank} base parameters: cond(Y_base) = {ex.condition:.6g} "
               f"(start {ex.initial:.6g}); limits {'met' if ex.limits_ok else 'NOT met'}; "
               f"wrote {out}")
