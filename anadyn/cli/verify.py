"""``anadyn verify ROBOT``: prove the identities of the derived equations symbolically and check
them numerically at random states (against the reference Newton–Euler, and Pinocchio).

    anadyn verify ROBOT [--states N] [--seed S] [--param NAME=VALUE …] [--json]
                        [--cache-dir DIR | --no-cache] [--base L --tip L --gravity g]

Two tables by default; ``--json`` prints one JSON object ``{robot, states, seed, proofs: [{name,
items, status, ok, detail}], checks: [{name, error, tol, ok, detail}], ok}`` (an error that is
not a number is ``null``).  Exit status 1 when a proof or a check fails.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from anadyn.cli import args


def command(robot: str = args.ROBOT,
            states: int = typer.Option(100, "--states", help="random states per check"),
            seed: int = typer.Option(0, "--seed", help="seed of the random states"),
            param: Optional[List[str]] = args.PARAM,
            as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            cache_dir: Optional[Path] = args.CACHE_DIR, no_cache: bool = args.NO_CACHE,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """Prove the identities symbolically and check them numerically at random states."""
    from anadyn.cli.progress import Progress
    from anadyn.dynamics.extras import extras
    from anadyn.numeric.evaluate import Evaluator
    from anadyn.verify.checks import numeric_checks
    from anadyn.verify.derivative_checks import derivative_checks, kinematic_checks
    from anadyn.verify.energy_checks import energy_proofs, extra_checks
    from anadyn.verify.proofs import Prover

    args.at_least(states, 1, "--states")
    cache = args.use_cache(cache_dir, no_cache)
    model = args.load(robot, base, tip, gravity)
    values = args.params(model, param)
    model.parameter_values(values)
    with Progress.of(progress, quiet) as pr:
        with args.derived(model, cache_dir, cache=cache, progress=pr) as dyn:
            with pr.stage("building the energies and joint reactions"):
                ex = extras(dyn)                # once, for the proofs and the checks
            with pr.stage("proving the identities"):
                proofs = Prover(dyn).all() + energy_proofs(dyn, ex=ex)
            with pr.stage(f"checking at {states} random states"):
                ev = Evaluator(dyn, values)     # one NumPy module for every check
                checks = numeric_checks(dyn, values, n_states=states, seed=seed, ev=ev)
                checks += extra_checks(dyn, values, states, seed, extras=ex, ev=ev)
                checks += kinematic_checks(dyn, values, max(1, states // 2), seed, ev=ev)
                checks += derivative_checks(dyn, values, max(1, states // 5), seed, ev=ev)
    rep = report(model.name, states, seed, proofs, checks)
    if as_json:
        typer.echo(args.json_text(rep))
    else:
        _tables(model.name, states, proofs, checks)
    if not rep["ok"]:
        raise typer.Exit(1)


def report(robot: str, states: int, seed: int, proofs, checks) -> dict:
    """The JSON object of ``verify --json`` (see the module docstring)."""
    return {"robot": robot, "states": states, "seed": seed,
            "proofs": [{"name": p.name, "items": p.items, "status": p.status, "ok": p.ok,
                        "detail": p.detail} for p in proofs],
            "checks": [{"name": c.name, "error": float(c.error), "tol": float(c.tol),
                        "ok": c.ok, "detail": c.detail} for c in checks],
            "ok": all(p.ok for p in proofs) and all(c.ok for c in checks)}


def _tables(robot: str, states: int, proofs, checks) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console(width=100)
    t = Table(title=f"{robot}: symbolic proofs (identities on every configuration)")
    t.add_column("identity")
    t.add_column("items", justify="right")
    t.add_column("result")
    for p in proofs:
        t.add_row(p.name, str(p.items), p.status + (f" ({p.detail})" if p.detail else ""))
    con.print(t)
    t = Table(title=f"{robot}: numeric checks at {states} random states")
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
    else:
        con.print(f"verification passed: {sum(p.status == 'proved' for p in proofs)} proofs, "
                  f"{len(checks)} numeric checks")
