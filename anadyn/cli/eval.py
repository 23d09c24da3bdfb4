"""``anadyn eval ROBOT --q …``: H, h, G and τ = H q̈ + h + G (+ F(q̇), the joints' friction) at
one state, from the derived equations (not from the reference Newton–Euler).

    anadyn eval ROBOT --q v1,… [--dq …] [--ddq …] [--param NAME=VALUE …] [--energy]
                      [--reactions] [--kinematics] [--json] [--cache-dir DIR | --no-cache]

The equations run as the generated C (:func:`anadyn.compile`, kept in the cache: the second
``eval`` of a robot neither derives nor compiles); with ``--no-cache`` a fresh derivation runs
in NumPy.  Missing ``--dq``/``--ddq`` mean zeros.  ``--json`` prints one strict JSON object
(``robot``, ``q``, ``dq``, ``ddq``, ``H`` as a list of rows, ``h``, ``G``, ``F`` only for a
model with friction, ``tau``; ``Ek``, ``Ep``, ``power`` (and ``dissipated``, Σ F_j q̇_j, with
friction), ``reactions``, and with ``--kinematics`` the tip frame's pose ``T`` (4×4), Jacobian
``J`` (6×N: velocity of the tip's origin, angular velocity; base frame) and ``Jdot_dq``, when
asked).  With drives H holds the armature on its diagonal.
A result that is not finite (inputs too large for floating point) is an error, exit status 2,
naming the outputs; with ``--json`` the object still goes to stdout, with ``null`` for those
numbers and the message under ``error``.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args
from anadyn.errors import InputError

#: Units of the scalar outputs (τ, h, G mix forces [N] and moments [N m] with the joint types).
UNITS = {"Ek": "J", "Ep": "J", "power": "W", "dissipated": "W"}


def command(robot: str = args.ROBOT,
            q: str = typer.Option(..., "--q", help="joint coordinates, comma-separated"),
            dq: Optional[str] = typer.Option(None, "--dq", help="joint velocities (default 0)"),
            ddq: Optional[str] = typer.Option(None, "--ddq",
                                              help="joint accelerations (default 0)"),
            param: Optional[List[str]] = args.PARAM,
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            energy: bool = typer.Option(False, "--energy", help="add Ek, Ep and the drive power"),
            reactions: bool = typer.Option(False, "--reactions",
                                           help="add the joint forces and moments"),
            kinematics: bool = typer.Option(False, "--kinematics",
                                            help="add the tip frame's pose T, Jacobian J and "
                                                 "Jdot dq"),
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            cache_dir: Optional[Path] = args.CACHE_DIR, no_cache: bool = args.NO_CACHE,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """Evaluate H, h, G and tau = H ddq + h + G from the derived equations."""
    import numpy as np

    from anadyn.cli.progress import Progress
    from anadyn.model.checks import check_physical
    from anadyn.numeric.evaluate import Evaluator
    from anadyn.numeric.extras import eval_extras

    cache = args.use_cache(cache_dir, no_cache)
    model = args.load(robot, base, tip, gravity)
    N = model.N
    qv, dqv, ddqv = (args.vector(q, N, "--q"), args.vector(dq, N, "--dq"),
                     args.vector(ddq, N, "--ddq"))
    values = args.params(model, param)
    model.parameter_values(values)          # a missing value is an error before deriving
    check_physical(model, values)
    out = {"robot": model.name, "q": qv, "dq": dqv, "ddq": ddqv}
    x, dx, ddx = np.array(qv), np.array(dqv), np.array(ddqv)
    with Progress.of(progress, quiet) as pr:
        if cache:
            arm = _compiled(model, values, cache_dir, pr)
        else:
            with args.derived(model, cache_dir, cache=False, progress=pr) as dyn:
                arm = None
        with pr.stage("evaluating the equations"), np.errstate(all="ignore"):
            try:
                if arm is not None:
                    H, h, G = arm.H(x), arm.h(x, dx), arm.G(x)
                    extra = _extras(arm, x, dx, ddx, energy, reactions)
                else:
                    ev = Evaluator(dyn, values)
                    H, h, G = ev.H(x), ev.h(x, dx), ev.G(x)
                    extra = eval_extras(dyn, values, x, dx, ddx, energy=energy,
                                        reactions=reactions)
                if kinematics:
                    f = arm if arm is not None else ev
                    extra.update(T=f.fk(x).tolist(), J=f.jacobian(x).tolist(),
                                 Jdot_dq=f.Jdot_dq(x, dx).tolist())
                tau = H @ ddx + h + G
                out.update(H=H.tolist(), h=h.tolist(), G=G.tolist())
                if model.has_friction:            # τ = H q̈ + h + G + F(q̇)
                    F = arm.F(dx) if arm is not None else ev.F(dx)
                    tau = tau + F
                    out["F"] = F.tolist()
                out["tau"] = tau.tolist()
                out.update(extra)
            except OverflowError:
                out["error"] = args.not_finite_message(["the evaluation"], _HINT)
    bad = args.non_finite({k: v for k, v in out.items() if k not in ("q", "dq", "ddq")})
    if bad and "error" not in out:
        out["error"] = args.not_finite_message(bad, _HINT)
    if as_json:
        typer.echo(args.json_text(out))
    elif "error" not in out:
        typer.echo(text(out))
    if "error" in out:
        raise InputError(out["error"])


_HINT = "the inputs (--q, --dq, --ddq, --param) are too large for double precision"


def _compiled(model, values, cache_dir, pr):
    """The compiled C of the model from the store (:func:`anadyn.compile`): derived and compiled
    on the first ``eval`` of a robot, loaded without either afterwards; the NumPy backend when
    the machine has no C compiler."""
    import warnings

    from anadyn.numeric.compiled import compile as compile_robot

    with pr.stage(f"deriving and compiling {model.name} (once; kept in the cache)"), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # no compiler: NumPy, as before
        return compile_robot(model, values, cache=cache_dir or True)


def _extras(arm, q, dq, ddq, energy: bool, reactions: bool) -> dict:
    """What ``--energy`` / ``--reactions`` add, from the compiled extras (the keys and layout of
    :func:`anadyn.numeric.extras.eval_extras`)."""
    out: dict = {}
    if energy:
        out["Ek"] = float(arm.Ek(q, dq))
        out["Ep"] = float(arm.Ep(q))
        out["power"] = float(arm.power(q, dq, ddq))
        if arm.model.has_friction:
            out["dissipated"] = float(arm.F(dq) @ dq)
    if reactions:
        F, M = arm.joint_F(q, dq, ddq), arm.joint_M(q, dq, ddq)
        out["reactions"] = [{"F": [float(v) for v in F[j]], "M": [float(v) for v in M[j]]}
                            for j in range(arm.N)]
    return out


def text(out: dict) -> str:
    """The readable output: H as a matrix, h, G, tau (and Ek, Ep, power with units), and the
    joint reactions as a table with one row per joint."""
    import numpy as np

    lines = ["H =", _indent(np.array2string(np.asarray(out["H"]), precision=6), 2)]

    def values(keys):
        for k in keys:
            if k in out:
                v = out[k]
                shown = (np.array2string(np.asarray(v), precision=6) if isinstance(v, list)
                         else f"{v:.6g} {UNITS[k]}")
                lines.append(f"{k:5s} = {shown}")

    values(("h", "G", "F", "tau"))
    for k, what in (("T", "pose of the tip frame, base frame"),
                    ("J", "its Jacobian: velocity of its origin; angular velocity")):
        if k in out:
            lines += [f"{k} ({what}) =",
                      _indent(np.array2string(np.asarray(out[k]), precision=6), 2)]
    values(("Jdot_dq", "Ek", "Ep", "power", "dissipated"))
    if "reactions" in out:
        lines.append("joint reactions: the force on body j from body j-1 and its moment about "
                     "the pole O_j (base frame)")
        head = ("F_x [N]", "F_y [N]", "F_z [N]", "M_x [N m]", "M_y [N m]", "M_z [N m]")
        lines.append("joint" + "".join(f"{h:>14s}" for h in head))
        for j, r in enumerate(out["reactions"], 1):
            lines.append(f"{j:5d}" + "".join(f"{v:14.6g}" for v in (*r["F"], *r["M"])))
    return "\n".join(lines)


def _indent(block: str, n: int) -> str:
    return "\n".join(" " * n + line for line in block.splitlines())
