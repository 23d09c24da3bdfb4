"""``anadyn sweep``: many states of a robot, or many perturbed closed loops, on Dask
(:mod:`anadyn.numeric.sweep`), written as Parquet partitions.

    anadyn sweep ROBOT --samples N --out DIR [--range NAME=LO:HI …] [--with H,fd] [--seed S]
    anadyn sweep control ROBOT --runs N --perturb P --out DIR [--duration T] [--seed S] …
        [--scheduler ADDRESS | --workers W] [--partition-rows R] [--param NAME=VALUE …] [--json]

States: columns ``q1..qN, dq1..dqN, ddq1..ddqN, tau1..tauN`` (``--with H``: ``H1_1..HN_N``,
``--with fd``: ``fd1..fdN``).  Closed loops: one row per run (``run, seed, k1..kN, k_dev,
e_max, e_rms, e_final, ok, error``).  ``DIR/part-00000.parquet …`` and ``DIR/_sweep.json``.
Without ``--scheduler`` a local cluster of ``--workers`` processes (default: one per CPU) runs
the sweep.  stdout: one line, or with ``--json`` ``{"kind", "robot", "out", "rows",
"partitions", "columns", "workers", "workers_used", "retried", "load_s", "wall_s",
"rows_per_s"}``.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args
from anadyn.errors import InputError


def command(
    words: List[str] = typer.Argument(..., metavar="[control] ROBOT", show_default=False,
                                      help="a built-in robot or a .yaml/.urdf path; 'control "
                                           "ROBOT' sweeps closed loops of Timofeev's law"),
    out: Optional[Path] = typer.Option(None, "--out", help="the output folder (required)"),
    samples: Optional[int] = typer.Option(None, "--samples",
                                          help="states: the number of rows N"),
    ranges: Optional[List[str]] = typer.Option(
        None, "--range", metavar="NAME=LO:HI",
        help="states: draw q, dq or ddq (all joints) or q3, dq3, … (one joint) uniformly in "
             "[LO, HI] (repeatable; default: the joint limits, else ±pi rad / ±1 m, |dq| ≤ "
             "2 rad/s / 1 m/s, |ddq| ≤ 5 rad/s^2 / 2 m/s^2)"),
    with_: Optional[str] = typer.Option(None, "--with", metavar="H,fd",
                                        help="states: also write H and/or fd = H^-1(tau-h-G)"),
    runs: Optional[int] = typer.Option(None, "--runs", help="control: the number of runs"),
    perturb: Optional[float] = typer.Option(None, "--perturb",
                                            help="control: body j's mass and inertia × "
                                                 "(1 + P·u), u uniform on [-1, 1], 0 ≤ P < 1"),
    duration: float = typer.Option(2.0, "--duration", help="control: seconds per run"),
    q0: Optional[str] = typer.Option(None, "--q0", help="control: centre of q_p(t)"),
    amplitude: Optional[str] = typer.Option(None, "--amplitude",
                                            help="control: amplitude of q_p(t), one number or "
                                                 "one per joint (default 0.5 rad, 0.1 m)"),
    period: float = typer.Option(2.0, "--period", help="control: period of q_p(t) [s]"),
    omega: float = typer.Option(10.0, "--omega", help="control: gains' natural frequency"),
    zeta: float = typer.Option(1.0, "--zeta", help="control: gains' damping ratio"),
    integrator: str = typer.Option("dop853", "--integrator",
                                   help="control: dop853, rk45 or taylor"),
    seed: int = typer.Option(0, "--seed", help="seed of the draws"),
    partition_rows: Optional[int] = typer.Option(None, "--partition-rows",
                                                 help="rows per partition (default 100000 "
                                                      "states, 10 runs)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="use the Dask cluster of this scheduler "
                                                 "(tcp://host:8786)"),
    workers: Optional[int] = typer.Option(None, "--workers",
                                          help="size of the local cluster (default: CPUs)"),
    connect_timeout: float = typer.Option(10.0, "--connect-timeout",
                                          help="seconds to wait for --scheduler"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    param: Optional[List[str]] = args.PARAM,
    base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
    gravity: Optional[str] = args.GRAVITY,
    cache_dir: Optional[Path] = args.CACHE_DIR,
    progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET,
) -> None:
    """Sweep states (q, dq, ddq -> tau) or perturbed closed loops on Dask; write Parquet."""
    control = len(words) == 2 and words[0] == "control"
    if len(words) > 1 and not control:
        raise InputError(f"unexpected argument '{words[1]}' (the modes are 'sweep ROBOT' and "
                         f"'sweep control ROBOT')")
    robot = words[-1]
    if out is None:
        raise InputError("--out DIR is required (the folder of the Parquet partitions)")
    out = args.output_folder(out, "--out")
    mode = "sweep control" if control else "sweep"
    foreign = ([("--samples", samples), ("--range", ranges), ("--with", with_)] if control else
               [("--runs", runs), ("--perturb", perturb), ("--q0", q0),
                ("--amplitude", amplitude)])
    used = [name for name, v in foreign if v]
    if used:
        raise InputError(f"{', '.join(used)}: not an option of '{mode}'")
    if control:
        if runs is None or perturb is None:
            raise InputError("sweep control needs --runs N and --perturb P")
        args.at_least(runs, 1, "--runs")
    else:
        if samples is None:
            raise InputError("--samples N is required (the number of states)")
        args.at_least(samples, 1, "--samples")
    if partition_rows is not None:
        args.at_least(partition_rows, 1, "--partition-rows")
    if workers is not None:
        args.at_least(workers, 1, "--workers")
    args.positive(connect_timeout, "--connect-timeout")
    model = args.load(robot, base, tip, gravity)
    values = args.params(model, param)
    outputs = [w.strip() for w in (with_ or "").split(",") if w.strip()]

    from anadyn.numeric import sweep as sw

    cache = True if cache_dir is None else cache_dir
    kw = dict(seed=seed, values=values, scheduler=scheduler, workers=workers, cache=cache,
              connect_timeout=connect_timeout)
    if partition_rows is not None:
        kw["partition_rows"] = partition_rows
    from anadyn.cli.progress import Progress

    with Progress.of(progress, quiet) as pr:
        with pr.stage(f"sweeping {model.name}{' (closed loops)' if control else ''}"):
            if control:
                N = model.N
                res = sw.sweep_control(
                    model, runs, perturb, out, duration=duration,
                    q0=None if q0 is None else args.vector(q0, N, "--q0"),
                    amplitude=None if amplitude is None else
                    args.per_joint(amplitude, N, "--amplitude", []),
                    period=period, omega=omega, zeta=zeta, integrator=integrator, **kw)
            else:
                res = sw.sweep(model, samples, out, ranges=ranges, outputs=outputs, **kw)
    if as_json:
        typer.echo(args.json_text(res.as_dict()))
        return
    typer.echo(res.summary())
