"""``anadyn simulate ROBOT``: free motion under gravity, or tracking under Timofeev's law.

    anadyn simulate ROBOT --integrator taylor|dop853|rk45 [--order K] --duration T
                   [--backend auto|c|numpy] [--q0 v1,… --dq0 …] [--param NAME=VALUE …]
                   [--control timofeev …] --out DIR

writes ``DIR/trajectory.csv`` (header ``t,q1..qN,dq1..dqN,E``, E = E_k + E_p) and the plots
``joints.png``, ``energy.png``, ``power.png`` and, under control, ``errors.png`` and
``control.csv`` (``t,qp1..,x1..,Q1..,power``).  See :mod:`anadyn.numeric.simulate`.  stdout
gets a summary line and the files written; ``--json`` one JSON object instead (:func:`summary`).
A motion that overflows (not finite) is an error, exit status 2, and nothing is written.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args
from anadyn.errors import InputError


def command(
    robot: str = args.ROBOT,
    integrator: str = typer.Option("taylor", "--integrator",
                                   help="taylor (power series), dop853 or rk45"),
    order: int = typer.Option(20, "--order", help="order K of the Taylor method"),
    backend: str = typer.Option("auto", "--backend",
                                help="the Taylor tape: auto (compiled C when a C compiler is "
                                     "there, else NumPy), c or numpy"),
    step: Optional[float] = typer.Option(None, "--step",
                                         help="fixed Taylor step [s] (default: controlled)"),
    rtol: float = typer.Option(1e-10, "--rtol", help="relative tolerance"),
    atol: float = typer.Option(1e-10, "--atol", help="absolute tolerance"),
    duration: Optional[float] = typer.Option(None, "--duration",
                                             help="simulated time T [s] (required)"),
    samples: int = typer.Option(401, "--samples", help="output samples over [0, T]"),
    q0: Optional[str] = typer.Option(None, "--q0", help="initial q (with --control: the "
                                     "centre / start of the programmed motion)"),
    dq0: Optional[str] = typer.Option(None, "--dq0", help="initial dq (free motion)"),
    param: Optional[List[str]] = typer.Option(None, "--param",
                                              help="NAME=VALUE, a parameter of the plant "
                                                   "(repeatable)"),
    control: str = typer.Option("none", "--control", help="none or timofeev"),
    trajectory: str = typer.Option("sin", "--trajectory",
                                   help="programmed q_p(t): sin, poly (quintic rest-to-rest "
                                        "move over T) or hold"),
    amplitude: Optional[str] = typer.Option(None, "--amplitude",
                                            help="sin: amplitude, poly: displacement; one "
                                                 "number or one per joint (default 0.5 rad, "
                                                 "0.1 m)"),
    period: float = typer.Option(2.0, "--period", help="sin: period [s]"),
    omega: float = typer.Option(10.0, "--omega", help="gains: natural frequency [rad/s]"),
    zeta: float = typer.Option(1.0, "--zeta", help="gains: damping ratio"),
    gain_a: Optional[str] = typer.Option(None, "--gain-a", help="diagonal of A (overrides "
                                         "--omega/--zeta)"),
    gain_b: Optional[str] = typer.Option(None, "--gain-b", help="diagonal of B"),
    x0: Optional[str] = typer.Option(None, "--x0", help="initial tracking error q − q_p"),
    dx0: Optional[str] = typer.Option(None, "--dx0", help="initial error of dq"),
    no_gyro: bool = typer.Option(False, "--no-gyro",
                                 help="drop the gyroscopic forces from the law"),
    model_param: Optional[List[str]] = typer.Option(None, "--model-param",
                                                    help="NAME=VALUE the controller believes "
                                                         "(stale parameters)"),
    perturb: float = typer.Option(0.0, "--perturb", help="controller parameters × (1 + "
                                  "perturb·u), u uniform on [−1, 1]"),
    seed: int = typer.Option(0, "--seed", help="seed for --perturb"),
    out: Optional[Path] = typer.Option(None, "--out", help="output folder (required)"),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="write the PNG plots"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object (a summary)"),
    base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
    gravity: Optional[str] = args.GRAVITY,
    cache_dir: Optional[Path] = args.CACHE_DIR, no_cache: bool = args.NO_CACHE,
    progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET,
) -> None:
    """Simulate free motion, or tracking under Timofeev's law; write CSV and plots."""
    import numpy as np

    from anadyn.cli.progress import Progress
    from anadyn.numeric.control import Polynomial, Sinusoid, Timofeev
    from anadyn.model.checks import check_physical
    from anadyn.numeric.simulate import INTEGRATORS
    from anadyn.numeric.simulate import simulate as run

    if duration is None:
        raise InputError("--duration T is required (seconds of simulated time)")
    if out is None:
        raise InputError("--out DIR is required (the folder for trajectory.csv and plots)")
    if integrator not in INTEGRATORS:
        raise InputError(f"--integrator expects one of {', '.join(INTEGRATORS)}, "
                         f"got '{integrator}'")
    if backend not in ("auto", "c", "numpy"):
        raise InputError(f"--backend expects auto, c or numpy, got '{backend}'")
    if backend != "auto" and integrator != "taylor":
        raise InputError(f"--backend {backend}: for --integrator taylor only")
    args.at_least(order, 2, "--order")
    args.positive(duration, "--duration")
    if step is not None:
        args.positive(step, "--step")
    if not (rtol >= 0 and atol >= 0 and rtol + atol > 0):
        raise InputError("--rtol and --atol must be ≥ 0 and not both zero")
    args.at_least(samples, 2, "--samples")
    if control not in ("none", "timofeev"):
        raise InputError(f"--control expects none or timofeev, got '{control}'")
    out = args.output_folder(out, "--out")
    cache = args.use_cache(cache_dir, no_cache)
    model = args.load(robot, base, tip, gravity)
    N = model.N
    values = args.params(model, param)
    qv = args.vector(q0, N, "--q0")
    law = None
    kw = {}
    ctrl_opts = dict(x0=x0, dx0=dx0, gain_a=gain_a, gain_b=gain_b, amplitude=amplitude,
                     model_param=model_param)
    if control == "none":
        used = [f"--{k.replace('_', '-')}" for k, v in ctrl_opts.items() if v]
        if no_gyro:
            used.append("--no-gyro")
        if perturb:
            used.append("--perturb")
        if used:
            raise InputError(f"{', '.join(used)}: only with --control timofeev")
        kw = dict(q0=qv, dq0=args.vector(dq0, N, "--dq0"))
        start = (kw["q0"], kw["dq0"])
    else:
        if dq0 is not None:
            raise InputError("--dq0: with --control the initial velocity is the programmed "
                             "one plus --dx0")
        if trajectory not in ("sin", "poly", "hold"):
            raise InputError(f"--trajectory expects sin, poly or hold, got '{trajectory}'")
        default_amp = [0.1 if b.joint.type.name == "prismatic" else 0.5
                       for b in model.bodies]
        amp = args.per_joint(amplitude, N, "--amplitude", default_amp)
        if trajectory == "sin":
            args.positive(period, "--period")
            traj = Sinusoid(qv, amp, 2 * math.pi / period, 0.0, N=N)
        elif trajectory == "poly":
            traj = Polynomial.quintic(qv, np.array(qv) + np.array(amp), duration)
        else:
            traj = Polynomial(np.array(qv)[None, :])
        args.positive(omega, "--omega")
        args.positive(zeta, "--zeta")
        A = [args.positive(a, "--gain-a") for a in args.per_joint(gain_a, N, "--gain-a", [])] \
            if gain_a else None
        B = [args.positive(b, "--gain-b") for b in args.per_joint(gain_b, N, "--gain-b", [])] \
            if gain_b else None
        if (A is None) != (B is None):
            raise InputError("--gain-a and --gain-b go together")
        if perturb < 0 or not math.isfinite(perturb):
            raise InputError(f"--perturb must be ≥ 0, got {perturb:g}")
        law = Timofeev(traj, omega=omega, zeta=zeta, A=A, B=B, gyro=not no_gyro,
                       params=args.params(model, model_param, "--model-param"),
                       perturb=perturb, seed=seed)
        kw = dict(control=law, x0=args.vector(x0, N, "--x0"), dx0=args.vector(dx0, N, "--dx0"))
        qp0, dqp0, _ = traj.eval(0.0)
        start = (np.asarray(qp0, float).ravel() + kw["x0"],
                 np.asarray(dqp0, float).ravel() + kw["dx0"])
    check_physical(model, values)
    values = model.parameter_values(values)     # every parameter has a number
    with Progress.of(progress, quiet) as pr:
        with args.derived(model, cache_dir, cache=cache, progress=pr) as dyn:
            with pr.stage("checking the initial state"):
                bad = _start_not_finite(dyn, values, *start)
            if bad:
                raise InputError(args.not_finite_message(bad, _HINT))
            with pr.stage(f"simulating {model.name} for {duration:g} s ({integrator})"), \
                    np.errstate(all="ignore"):
                if pr.live:
                    pr.close()          # the simulation's own progress bar takes the line
                try:
                    res = run(dyn, duration, integrator, order=order, step=step, rtol=rtol,
                              atol=atol, params=values, samples=samples, progress=pr.live,
                              backend=backend, cache=(cache_dir or True) if cache else False,
                              **kw)
                except (OverflowError, ZeroDivisionError):
                    res = None
    bad = ["the motion"] if res is None else _not_finite(res)
    if bad:
        raise InputError(args.not_finite_message(bad, _HINT))
    try:
        files = res.save(out, plots=plots)
    except OSError as e:
        raise InputError(f"--out {out}: {e.strerror or e}") from None
    if as_json:
        typer.echo(args.json_text(summary(res, files)))
        return
    typer.echo(res.summary())
    for f in files:
        typer.echo(f"wrote {f}")


_HINT = "the initial state, parameters or gains are too large for double precision"


def _start_not_finite(dyn, values, q, dq) -> list[str]:
    """What is not finite at the initial state (q, q̇): E_k, E_p, or q̈ of the free motion
    q̈ = H⁻¹(−h − G) — each a sign that the numbers overflow before the first step."""
    import numpy as np

    from anadyn.numeric.forward import ForwardDynamics
    from anadyn.numeric.simulate import energy

    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    with np.errstate(all="ignore"):
        Ek, Ep = energy(dyn, values, q, dq)
        try:
            ddq = ForwardDynamics(dyn, values)(q, dq)
        except ArithmeticError:
            ddq = np.nan
    return [f"{name} at t = 0" for name, v in (("E_k", Ek), ("E_p", Ep), ("ddq", ddq))
            if not np.isfinite(v).all()]


def _not_finite(res) -> list[str]:
    """The simulated quantities (q, dq, E, Q) that are not finite, with the first time."""
    import numpy as np

    out = []
    for name in ("q", "dq", "E", "Q"):
        a = np.asarray(getattr(res, name), dtype=float)
        bad = ~np.isfinite(a.reshape(len(res.t), -1)).all(axis=1)
        if bad.any():
            out.append(f"{name} from t = {res.t[np.argmax(bad)]:g} s")
    return out


def summary(res, files) -> dict:
    """The JSON object of ``simulate --json``: robot, integrator, order (Taylor, else null),
    backend (Taylor: ``c`` or ``numpy``; SciPy: ``python``), duration [s], samples, steps,
    evaluations, ``wall_s`` (the integration only), ``setup_s`` (building the tape and loading
    or compiling its C, or the right-hand side), energy drift (free motion, else null), the
    final state, the final tracking error (with control, else null) and the files."""
    free = res.control is None and not res.Q.any()
    return {"robot": res.robot, "integrator": res.integrator, "order": res.order,
            "backend": res.info.get("backend"),
            "duration": float(res.t[-1]), "samples": len(res.t), "steps": int(res.steps),
            "evaluations": int(res.evaluations), "wall_s": float(res.wall),
            "setup_s": float(res.info.get("setup_s", math.nan)),
            "energy_drift": res.energy_drift() if free else None,
            "q": res.q[-1].tolist(), "dq": res.dq[-1].tolist(),
            "x": None if res.x is None else res.x[-1].tolist(),
            "files": [str(f) for f in files]}
