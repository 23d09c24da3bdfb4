"""``anadyn eval ROBOT --q …``: H, h, G and τ = H q̈ + h + G at one state, from the derived
equations (not from the reference Newton–Euler).

    anadyn eval ROBOT --q v1,… [--dq …] [--ddq …] [--param NAME=VALUE …] [--energy]
                      [--reactions] [--json] [--cache-dir DIR | --no-cache]

Missing ``--dq``/``--ddq`` mean zeros.  ``--json`` prints one strict JSON object (``robot``,
``q``, ``dq``, ``ddq``, ``H`` as a list of rows, ``h``, ``G``, ``tau``; ``Ek``, ``Ep``, ``power``
and ``reactions`` when asked).  A result that is not finite (inputs too large for floating
point) is an error, exit status 2, naming the outputs; with ``--json`` the object still goes to
stdout, with ``null`` for those numbers and the message under ``error``.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args
from anadyn.errors import InputError

#: Units of the scalar outputs (τ, h, G mix forces [N] and moments [N m] with the joint types).
UNITS = {"Ek": "J", "Ep": "J", "power": "W"}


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
    with Progress.of(progress, quiet) as pr:
        with args.derived(model, cache_dir, cache=cache, progress=pr) as dyn:
            with pr.stage("evaluating the equations"), np.errstate(all="ignore"):
                x, dx, ddx = np.array(qv), np.array(dqv), np.array(ddqv)
                try:
                    ev = Evaluator(dyn, values)
                    H, h, G = ev.H(x), ev.h(x, dx), ev.G(x)
                    tau = H @ ddx + h + G
                    out.update(H=H.tolist(), h=h.tolist(), G=G.tolist(), tau=tau.tolist())
                    out.update(eval_extras(dyn, values, x, dx, ddx, energy=energy,
                                           reactions=reactions))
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


def text(out: dict) -> str:
    """The readable output: H as a matrix, h, G, tau (and Ek, Ep, power with units), and the
    joint reactions as a table with one row per joint."""
    import numpy as np

    lines = ["H =", _indent(np.array2string(np.asarray(out["H"]), precision=6), 2)]
    for k in ("h", "G", "tau", "Ek", "Ep", "power"):
        if k in out:
            v = out[k]
            shown = (np.array2string(np.asarray(v), precision=6) if isinstance(v, list)
                     else f"{v:.6g} {UNITS[k]}")
            lines.append(f"{k:5s} = {shown}")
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
