"""``anadyn identify ROBOT DATA.csv``: the inertial (and drive) parameters from measured data.

    anadyn identify ROBOT DATA.csv [--method ols|wls|physical] [--out FILE.yaml]
                    [--validate OTHER.csv] [--param NAME=VALUE …] [--json]

DATA.csv has the header ``t,q1..qN,dq1..dqN,ddq1..ddqN,tau1..tauN`` (dq, ddq optional: then
estimated from q, :mod:`anadyn.numeric.identify`).  Prints the base parameters identified
(value, standard deviation, the robot file's value), the condition number of the stacked base
regressor and the fit's residual per joint; ``--validate`` the prediction error on another
recording; ``--out`` writes the robot with the identified values as YAML.  ``--json`` prints
``{"robot", "method", "samples", "estimated", "cutoff_hz", "cond", "base": [{"name", "value",
"sigma", "file"}], "standard": {name: value}, "fit": {"rms", "relative"}, "validation"}``.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args


def command(robot: str = args.ROBOT,
            data: Path = typer.Argument(..., metavar="DATA.csv", show_default=False,
                                        help="t,q1..qN[,dq1..,ddq1..],tau1..tauN samples"),
            method: str = typer.Option("physical", "--method",
                                       help="ols | wls | physical (physically consistent, "
                                            "needs cvxpy)"),
            out: Optional[Path] = typer.Option(None, "--out",
                                               help="write the identified robot (YAML)"),
            validate: Optional[Path] = typer.Option(None, "--validate", metavar="OTHER.csv",
                                                    help="the prediction error on another "
                                                         "recording"),
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            param: Optional[List[str]] = args.PARAM,
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY) -> None:
    """Identify the base parameters (and a physically consistent robot) from measured data."""
    from anadyn.errors import InputError
    from anadyn.numeric.identify import METHODS, identified_yaml, identify, read_csv

    if method not in METHODS:
        raise InputError(f"--method: unknown method '{method}' (one of {', '.join(METHODS)})")
    out = args.output_file(out, "--out")
    model = args.load(robot, base, tip, gravity)
    values = args.params(model, param)
    d = read_csv(data, model.N)
    other = read_csv(validate, model.N) if validate is not None else None
    r = identify(model, d, method, values)
    theta0_b = r.K @ r.theta0
    val = r.validate(other) if other is not None else None
    if out is not None:
        args.write(out, identified_yaml(r), "--out")
    if as_json:
        typer.echo(args.json_text({
            "robot": model.name, "method": method, "samples": d.S,
            "estimated": list(d.estimated), "cutoff_hz": d.cutoff, "cond": r.cond,
            "base": [{"name": n, "value": float(v), "sigma": float(s), "file": float(f)}
                     for n, v, s, f in zip(r.base_names, r.theta_base, r.sigma, theta0_b)],
            "standard": {n: float(x) for n, x in zip(r.names, r.theta)},
            "fit": {"rms": r.rms.tolist(), "relative": r.relative.tolist()},
            "validation": None if val is None else {k: v.tolist() for k, v in val.items()}}))
        return
    typer.echo(f"{model.name}: {method} from {d.S} samples of {data.name}"
               + (f" ({', '.join(d.estimated)} estimated: Butterworth order 4, zero phase, "
                  f"cut-off {d.cutoff:.4g} Hz = fs/20)" if d.estimated else ""))
    typer.echo(f"condition number of the stacked base regressor: {r.cond:.4g}")
    w = max(len(n) for n in r.base_names)
    typer.echo(f"  {'':{w}s}  {'identified':>13s}  {'sigma':>10s}  {'robot file':>13s}")
    for n, v, s, f in zip(r.base_names, r.theta_base, r.sigma, theta0_b):
        typer.echo(f"  {n:{w}s}  {v:13.6g}  {s:10.3g}  {f:13.6g}")
    typer.echo("fit residual RMS per joint: " + ", ".join(
        f"{x:.4g} ({100 * e:.3g}%)" for x, e in zip(r.rms, r.relative)))
    if val is not None:
        typer.echo(f"validation on {validate.name}: RMS per joint " + ", ".join(
            f"{x:.4g} ({100 * e:.3g}%)" for x, e in zip(val["rms"], val["relative"])))
    if out is not None:
        typer.echo(f"wrote {out}")
