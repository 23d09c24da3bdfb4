"""``anadyn derive ROBOT``: write out the equations of motion in the paper's three forms.

    anadyn derive ROBOT [--form 1|2|3|all] [--python FILE] [--latex FILE] [--c DIR [--c-extras]]
                        [--casadi FILE] [--jax FILE]
                        [--cache | --cache-dir DIR | --no-cache] [--base L --tip L --gravity g]

The equations go to stdout; ``--python``, ``--latex``, ``--c``, ``--casadi`` and ``--jax`` also
write the NumPy module, the LaTeX document, ``anadyn_<name>.h/.c``, the module of
``casadi.Function`` objects and the module of JAX functions from the same derivation.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from anadyn.cli import args
from anadyn.errors import InputError


def command(robot: str = args.ROBOT,
            form: str = typer.Option("all", "--form", help="1, 2, 3 or all"),
            python: Optional[Path] = typer.Option(None, "--python",
                                                  help="write a standalone NumPy module"),
            latex: Optional[Path] = typer.Option(None, "--latex", help="write a LaTeX document"),
            c: Optional[Path] = typer.Option(None, "--c", help="write anadyn_<name>.h/.c here"),
            c_extras: bool = typer.Option(False, "--c-extras",
                                          help="with --c: also energies, drive power and joint "
                                               "forces"),
            casadi: Optional[Path] = typer.Option(None, "--casadi",
                                                  help="write a module of casadi.Function "
                                                       "objects"),
            jax: Optional[Path] = typer.Option(None, "--jax",
                                               help="write a module of JAX functions (64-bit)"),
            base: Optional[str] = args.BASE, tip: Optional[str] = args.TIP,
            gravity: Optional[str] = args.GRAVITY,
            cache: bool = typer.Option(False, "--cache",
                                       help="reuse subsystem formulas from the cache"),
            cache_dir: Optional[Path] = typer.Option(None, "--cache-dir",
                                                     help="the cache folder (implies --cache; "
                                                          "default $ANADYN_CACHE_DIR or "
                                                          "~/.cache/anadyn)"),
            no_cache: bool = args.NO_CACHE,
            progress: Optional[bool] = args.PROGRESS, quiet: bool = args.QUIET) -> None:
    """Write out the equations of motion in the paper's three forms."""
    from anadyn.cli.progress import Progress
    from anadyn.codegen.text import render

    forms = args.FORMS.get(form)
    if forms is None:
        raise InputError(f"--form expects 1, 2, 3 or all, got '{form}'")
    if c_extras and c is None:
        raise InputError("--c-extras goes with --c DIR (the folder for the C files)")
    if no_cache and cache:
        raise InputError("--no-cache and --cache contradict each other")
    python = args.output_file(python, "--python")
    latex = args.output_file(latex, "--latex")
    c = args.output_folder(c, "--c")
    modules = {flag: f for flag, f in (("--casadi", args.output_file(casadi, "--casadi")),
                                       ("--jax", args.output_file(jax, "--jax")))
               if f is not None}
    model = args.load(robot, base, tip, gravity)
    with Progress.of(progress, quiet) as pr:
        with args.derived(model, cache_dir, cache=args.use_cache(cache_dir, no_cache),
                          reuse=cache or cache_dir is not None, forms=forms,
                          progress=pr) as dyn:
            with pr.stage("writing out form " + ", ".join(forms)):
                text = render(dyn, forms)
            if python is not None:
                with pr.stage(f"writing the NumPy module {python}"):
                    from anadyn.codegen.numpy_backend import render as render_py

                    args.write(python, render_py(dyn, None, title=model.title,
                                                 p_default=_defaults(model, dyn)), "--python")
            if latex is not None:
                with pr.stage(f"writing the LaTeX document {latex}"):
                    from anadyn.codegen.latex_backend import render as render_tex

                    args.write(latex, render_tex(dyn), "--latex")
            if c is not None:
                with pr.stage(f"writing the C code into {c}"):
                    from anadyn.codegen.c_backend import write as write_c

                    write_c(dyn, c, extras=c_extras)
            for flag, path in modules.items():
                what = "CasADi" if flag == "--casadi" else "JAX"
                with pr.stage(f"writing the {what} module {path}"):
                    if flag == "--casadi":
                        from anadyn.codegen.casadi_backend import render as render_fw
                    else:
                        from anadyn.codegen.jax_backend import render as render_fw

                    args.write(path, render_fw(dyn, title=model.title,
                                               p_default=_defaults(model, dyn)), flag)
    typer.echo(text, nl=False)


def _defaults(model, dyn) -> Optional[list[float]]:
    """The parameter vector p of the model's numeric defaults, None when one has no value."""
    try:
        vals = model.parameter_values()
    except InputError:
        return None
    return [vals[str(s)] for s in dyn.params]
