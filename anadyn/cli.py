"""The command line (a stable contract; see DESIGN.md).

    anadyn list
    anadyn derive ROBOT [--form 1|2|3|all] [--latex FILE] [--python FILE] [--c DIR]
    anadyn ops ROBOT --json
    anadyn eval ROBOT --q v1,v2,… [--dq …] [--ddq …] [--param NAME=VALUE …] --json
    anadyn verify ROBOT [--states N] [--seed S] [--param NAME=VALUE …]

ROBOT is a built-in name or a path to a .yaml description.  Bad input prints one line naming
the file, body and field, and exits with status 2; a failed verification exits with status 1.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import List, Optional

import typer

from anadyn.errors import AnadynError, InputError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Closed-form equations of motion of serial manipulators.")


def _load(robot: str, base=None, tip=None, gravity=None):
    from anadyn.model.library import load_robot

    return load_robot(robot, base=base, tip=tip, gravity=gravity)


BASE = typer.Option(None, "--base", help="URDF: the link the chain starts from")
TIP = typer.Option(None, "--tip", help="URDF: the link the chain ends at")
GRAVITY = typer.Option(None, "--gravity", help="gravity vector gx,gy,gz (m/s^2)")


def _params(model, items: Optional[List[str]]) -> dict:
    """--param NAME=VALUE, checked against the model's parameters."""
    from anadyn.model.expr import parse_expr, to_float, is_numeric

    known = {str(s) for s in model.parameters}
    out = {}
    for it in items or []:
        if "=" not in it:
            raise InputError(f"--param expects NAME=VALUE, got '{it}'")
        name, val = (x.strip() for x in it.split("=", 1))
        if name not in known:
            raise InputError(f"--param {name}: the model has no parameter '{name}' "
                             f"(its parameters: {', '.join(sorted(known)) or 'none'})",
                             source=model.source)
        e = parse_expr(val, where={"source": "--param", "field": name})
        if not is_numeric(e):
            raise InputError(f"--param {name}: '{val}' is not a number")
        out[name] = to_float(e)
    return out


def _vector(text: Optional[str], n: int, flag: str) -> list[float]:
    if text is None:
        return [0.0] * n
    parts = [p for p in text.replace(" ", "").split(",") if p != ""]
    if len(parts) != n:
        raise InputError(f"{flag} expects {n} comma-separated numbers (one per joint), "
                         f"got {len(parts)}")
    out = []
    for p in parts:
        try:
            x = float(p)
        except ValueError:
            raise InputError(f"{flag}: '{p}' is not a number") from None
        if not math.isfinite(x):
            raise InputError(f"{flag}: '{p}' is not a finite number")
        out.append(x)
    return out


@app.command("list")
def list_cmd():
    """The built-in robots."""
    from anadyn.model.library import list_robots

    for name, title in list_robots():
        typer.echo(f"{name:16s} {title}")


@app.command()
def derive(robot: str,
           form: str = typer.Option("all", "--form", help="1, 2, 3 or all"),
           python: Optional[Path] = typer.Option(None, "--python",
                                                 help="write a standalone NumPy module"),
           latex: Optional[Path] = typer.Option(None, "--latex", help="write a LaTeX document"),
           c: Optional[Path] = typer.Option(None, "--c", help="write anadyn_<name>.h/.c here"),
           c_extras: bool = typer.Option(False, "--c-extras",
                                         help="with --c: also energies, drive power and joint "
                                         "forces"),
           base: Optional[str] = BASE, tip: Optional[str] = TIP,
           gravity: Optional[str] = GRAVITY,
           cache: bool = typer.Option(False, "--cache",
                                      help="reuse subsystem formulas from the cache"),
           cache_dir: Optional[Path] = typer.Option(None, "--cache-dir",
                                                    help="the cache folder (implies --cache; "
                                                    "default ~/.cache/anadyn or "
                                                    "$ANADYN_CACHE_DIR)")):
    """Write out the equations of motion in the paper's three forms."""
    from anadyn.codegen.text import render
    from anadyn.derivation import derive as run

    forms = {"1": ("1",), "2": ("2",), "3": ("3",), "all": ("1", "2", "3")}.get(form)
    if forms is None:
        raise InputError(f"--form expects 1, 2, 3 or all, got '{form}'")
    for path in (python, latex):
        if path is not None and not Path(path).parent.exists():
            raise InputError(f"{path}: the folder {Path(path).parent} does not exist")
    if c is not None and Path(c).exists() and not Path(c).is_dir():
        raise InputError(f"--c {c}: not a folder")
    model = _load(robot, base, tip, gravity)
    report = None
    if cache or cache_dir is not None:
        from anadyn.derivation import derive_with_reuse

        dyn, report = derive_with_reuse(model, cache_dir)
    else:
        dyn = run(model)
    text = render(dyn, forms)
    if python is not None:
        from anadyn.codegen.numpy_backend import render as render_py

        p = None
        try:
            vals = model.parameter_values()
            p = [vals[str(s)] for s in dyn.params]
        except InputError:
            p = None
        src = render_py(dyn, None, title=model.title, p_default=p)
        _write(python, src)
    if latex is not None:
        from anadyn.codegen.latex_backend import render as render_tex

        _write(latex, render_tex(dyn))
    if c is not None:
        from anadyn.codegen.c_backend import write as write_c

        write_c(dyn, c, extras=c_extras)
    typer.echo(text, nl=False)
    if report is not None:
        typer.echo(report.summary(), err=True)      # stdout stays the equations only


def _write(path: Path, text: str) -> None:
    """Write through a temporary file, so that nothing is left half-written."""
    path = Path(path)
    if path.parent and not path.parent.exists():
        raise InputError(f"{path}: the folder {path.parent} does not exist")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


@app.command("eval")
def eval_cmd(robot: str,
             q: str = typer.Option(..., "--q", help="joint coordinates, comma-separated"),
             dq: Optional[str] = typer.Option(None, "--dq"),
             ddq: Optional[str] = typer.Option(None, "--ddq"),
             param: Optional[List[str]] = typer.Option(None, "--param", help="NAME=VALUE"),
             as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
             energy: bool = typer.Option(False, "--energy", help="add Ek, Ep and the drive power"),
             reactions: bool = typer.Option(False, "--reactions",
                                            help="add the joint forces and moments"),
             base: Optional[str] = BASE, tip: Optional[str] = TIP,
             gravity: Optional[str] = GRAVITY):
    """Evaluate H, h, G and tau = H ddq + h + G from the derived equations."""
    import numpy as np

    from anadyn.derivation import derive as run
    from anadyn.numeric.evaluate import Evaluator

    model = _load(robot, base, tip, gravity)
    N = model.N
    qv, dqv, ddqv = _vector(q, N, "--q"), _vector(dq, N, "--dq"), _vector(ddq, N, "--ddq")
    values = _params(model, param)
    model.parameter_values(values)          # a missing value is an error before deriving
    from anadyn.model.checks import check_physical

    check_physical(model, values)
    dyn = run(model)
    ev = Evaluator(dyn, values)
    H = ev.H(np.array(qv))
    h = ev.h(np.array(qv), np.array(dqv))
    G = ev.G(np.array(qv))
    tau = H @ np.array(ddqv) + h + G
    out = {"robot": model.name, "q": qv, "dq": dqv, "ddq": ddqv, "H": H.tolist(),
           "h": h.tolist(), "G": G.tolist(), "tau": tau.tolist()}
    if energy or reactions:
        from anadyn.numeric.extras import eval_extras

        out.update(eval_extras(dyn, values, np.array(qv), np.array(dqv), np.array(ddqv),
                               energy=energy, reactions=reactions))
    if as_json:
        typer.echo(json.dumps(out))
    else:
        for k, v in out.items():
            if k not in ("robot", "q", "dq", "ddq"):
                typer.echo(f"{k} = {v if k == 'reactions' else np.array2string(np.asarray(v), precision=6)}")


@app.command()
def ops(robot: str, as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
        base: Optional[str] = BASE, tip: Optional[str] = TIP, gravity: Optional[str] = GRAVITY):
    """Operation counts of the generated functions (counted on the straight-line code)."""
    from anadyn.codegen.c_backend import programs
    from anadyn.symbolic.program import ops_table
    from anadyn.derivation import derive as run

    model = _load(robot, base, tip, gravity)
    table = ops_table(programs(run(model)))
    if as_json:
        typer.echo(json.dumps(table))
        return
    typer.echo(f"{'function':10s} {'mul':>6s} {'add':>6s} {'div':>6s} {'trig':>6s} {'call':>6s}")
    for name, o in table.items():
        typer.echo(f"{name:10s} {o['mul']:6d} {o['add']:6d} {o['div']:6d} {o['trig']:6d} "
                   f"{o['call']:6d}")


@app.command()
def verify(robot: str,
           states: int = typer.Option(100, "--states", help="random states per check"),
           seed: int = typer.Option(0, "--seed"),
           param: Optional[List[str]] = typer.Option(None, "--param", help="NAME=VALUE"),
           base: Optional[str] = BASE, tip: Optional[str] = TIP,
           gravity: Optional[str] = GRAVITY):
    """Prove the identities symbolically and check them numerically at random states."""
    from rich.console import Console
    from rich.table import Table

    from anadyn.derivation import derive as run
    from anadyn.verify.checks import numeric_checks
    from anadyn.verify.proofs import Prover

    if states < 1:
        raise InputError("--states must be at least 1")
    from anadyn.verify.energy_checks import energy_proofs, extra_checks

    model = _load(robot, base, tip, gravity)
    values = _params(model, param)
    model.parameter_values(values)
    dyn = run(model)
    proofs = Prover(dyn).all() + energy_proofs(dyn)
    checks = numeric_checks(dyn, values, n_states=states, seed=seed)
    checks += extra_checks(dyn, values, states, seed)
    con = Console(width=100)
    t = Table(title=f"{model.name}: symbolic proofs (identities on every configuration)")
    t.add_column("identity")
    t.add_column("items", justify="right")
    t.add_column("result")
    for p in proofs:
        t.add_row(p.name, str(p.items), p.status + (f" ({p.detail})" if p.detail else ""))
    con.print(t)
    t = Table(title=f"{model.name}: numeric checks at {states} random states")
    t.add_column("check")
    t.add_column("worst relative error", justify="right")
    t.add_column("tolerance", justify="right")
    t.add_column("result")
    for c in checks:
        t.add_row(c.name, f"{c.error:.2e}", f"{c.tol:.0e}",
                  ("ok" if c.ok else "FAILED") + (f" ({c.detail})" if c.detail else ""))
    con.print(t)
    bad = [p.name for p in proofs if not p.ok] + [c.name for c in checks if not c.ok]
    if bad:
        con.print(f"verification FAILED: {', '.join(bad)}")
        raise typer.Exit(1)
    con.print(f"verification passed: {sum(p.status == 'proved' for p in proofs)} proofs, "
              f"{len(checks)} numeric checks")


def _register_commands() -> None:
    import importlib
    import pkgutil

    import anadyn.commands as pkg

    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        importlib.import_module(f"anadyn.commands.{info.name}").register(app)


_register_commands()


def main(argv=None) -> int:
    """Entry point: every AnadynError becomes one line on stderr and exit status 2."""
    try:
        rc = app(args=argv, standalone_mode=False)   # a typer.Exit comes back as its code
        if isinstance(rc, int) and rc:
            return rc
    except AnadynError as e:
        typer.echo(f"anadyn: error: {e}", err=True)
        return 2
    except typer.Exit as e:
        return e.exit_code
    except Exception as e:  # the command-line parser's usage errors (Typer's bundled Click)
        if hasattr(e, "format_message") and hasattr(e, "exit_code"):
            typer.echo(f"anadyn: error: {e.format_message()}", err=True)
            return 2
        if type(e).__name__ == "Abort":
            return 130
        raise
    return 0


if __name__ == "__main__":
    sys.exit(main())


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
