"""The argument readers and shared options of every command (the one module commands share).

Readers turn command-line text into checked values and raise :class:`anadyn.errors.InputError`
with one line naming the option (exit status 2).  :func:`derived` is the one place a command
gets its :class:`~anadyn.derivation.Dynamics` from; the command passes that one result on
to code generation, evaluation, verification and simulation.

Nothing heavy is imported here at module level (SymPy, SymEngine, NumPy, Rich, …): the command
modules import this one when the app is built, and ``anadyn --help`` / ``anadyn list`` stay fast.
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, List, Optional

import typer

from anadyn.errors import InputError

# -- shared options -------------------------------------------------------------------------------
ROBOT = typer.Argument(..., metavar="ROBOT", show_default=False,
                       help="a built-in robot (see 'anadyn list') or a .yaml/.urdf path")
BASE = typer.Option(None, "--base", metavar="LINK", help="URDF: the link the chain starts from")
TIP = typer.Option(None, "--tip", metavar="LINK", help="URDF: the link the chain ends at")
GRAVITY = typer.Option(None, "--gravity", metavar="GX,GY,GZ",
                       help="gravity vector gx,gy,gz in the base frame [m/s^2]")
PARAM = typer.Option(None, "--param", metavar="NAME=VALUE",
                     help="NAME=VALUE, a parameter's number (repeatable)")
CACHE_DIR = typer.Option(None, "--cache-dir", metavar="DIR",
                         help="the cache folder of derived results (default $ANADYN_CACHE_DIR "
                         "or ~/.cache/anadyn)")
NO_CACHE = typer.Option(False, "--no-cache",
                        help="derive afresh: neither read nor write the cache")
PROGRESS = typer.Option(None, "--progress/--no-progress",
                        help="name the stage of long steps on stderr (default: when stderr is a "
                             "terminal)")
QUIET = typer.Option(False, "--quiet", "-q", help="nothing on stderr but errors")

#: The written-out forms ``--form`` chooses from.
FORMS = {"1": ("1",), "2": ("2",), "3": ("3",), "all": ("1", "2", "3")}


# -- readers --------------------------------------------------------------------------------------
def load(robot: str, base: Optional[str] = None, tip: Optional[str] = None,
         gravity: Optional[str] = None):
    """The :class:`~anadyn.model.model.Model` named by ROBOT (built-in name or path), with the
    URDF chain options ``--base``/``--tip`` and the ``--gravity`` vector."""
    from anadyn.model.library import load_robot

    return load_robot(robot, base=base, tip=tip, gravity=gravity)


def params(model, items: Optional[List[str]], flag: str = "--param") -> dict[str, float]:
    """``--param NAME=VALUE …`` as ``{name: value}``, each name checked against the model's
    parameters and each value a finite number (a small expression such as ``2*pi`` is read by
    the model's safe parser)."""
    from anadyn.model.expr import is_numeric, parse_expr, to_float

    known = {str(s) for s in model.parameters}
    out = {}
    for it in items or []:
        if "=" not in it:
            raise InputError(f"{flag} expects NAME=VALUE, got '{it}'")
        name, val = (x.strip() for x in it.split("=", 1))
        if name not in known:
            raise InputError(f"{flag} {name}: the model has no parameter '{name}' "
                             f"(its parameters: {', '.join(sorted(known)) or 'none'})",
                             source=model.source)
        e = parse_expr(val, where={"source": flag, "field": name})
        if not is_numeric(e):
            raise InputError(f"{flag} {name}: '{val}' is not a number")
        x = to_float(e)
        if not math.isfinite(x):
            raise InputError(f"{flag} {name}: '{val}' is not a finite number")
        out[name] = x
    return out


def number(text: str, flag: str) -> float:
    """One finite number."""
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{flag}: '{text}' is not a number") from None
    if not math.isfinite(x):
        raise InputError(f"{flag}: '{text}' is not a finite number")
    return x


def vector(text: Optional[str], n: int, flag: str) -> list[float]:
    """``v1,v2,…,vn``: n comma-separated finite numbers, one per joint (None: n zeros)."""
    if text is None:
        return [0.0] * n
    parts = [p for p in text.replace(" ", "").split(",") if p != ""]
    if len(parts) != n:
        raise InputError(f"{flag} expects {n} comma-separated numbers (one per joint), "
                         f"got {len(parts)}")
    return [number(p, flag) for p in parts]


def per_joint(text: Optional[str], n: int, flag: str, default) -> list[float]:
    """One number for every joint, or n comma-separated numbers (None: ``default``)."""
    if text is None:
        return [float(x) for x in default]
    parts = [p for p in text.replace(" ", "").split(",") if p]
    if len(parts) == 1:
        return [number(parts[0], flag)] * n
    return vector(text, n, flag)


def positive(x: float, flag: str) -> float:
    """x itself, when it is a finite number > 0."""
    if not (math.isfinite(x) and x > 0):
        raise InputError(f"{flag} must be a positive number, got {x:g}")
    return x


def at_least(k: int, smallest: int, flag: str) -> int:
    """k itself, when k ≥ smallest."""
    if k < smallest:
        raise InputError(f"{flag} must be at least {smallest}, got {k}")
    return k


def output_file(path: Optional[Path], flag: str) -> Optional[Path]:
    """A file to write: its folder must exist (checked before any long computation)."""
    if path is None:
        return None
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{flag} {path}: is a folder, not a file")
    if not path.parent.is_dir():
        raise InputError(f"{flag} {path}: the folder {path.parent} does not exist")
    return path


def output_folder(path: Optional[Path], flag: str) -> Optional[Path]:
    """A folder to write into (made when missing): it must not be a file."""
    if path is not None and Path(path).exists() and not Path(path).is_dir():
        raise InputError(f"{flag} {path}: exists and is not a folder")
    return None if path is None else Path(path)


def write(path: Path, text: str, flag: str) -> None:
    """Write a whole file at once (through a temporary file: never half-written)."""
    from anadyn.files import atomic_write

    try:
        atomic_write(path, text)
    except OSError as e:
        raise InputError(f"{flag} {path}: {e.strerror or e}") from None


# -- the derivation -------------------------------------------------------------------------------
def use_cache(cache_dir: Optional[Path], no_cache: bool, *, default: bool = True) -> bool:
    """Whether a command keeps and reuses its derivation in the store (:mod:`anadyn.store`):
    yes unless ``--no-cache``; ``--cache-dir DIR`` says where."""
    if no_cache and cache_dir is not None:
        raise InputError("--no-cache and --cache-dir contradict each other")
    if no_cache:
        return False
    return default or cache_dir is not None


@contextmanager
def derived(model, cache_dir: Optional[Path] = None, *, cache: bool = True, reuse: bool = False,
            forms=(), progress=None) -> Iterator:
    """The sealed :class:`~anadyn.derivation.Dynamics` of ``model`` every command works from —
    derived at most once per command, and not at all when the store holds it.

    ``with derived(model, cache_dir, cache=…, progress=…) as dyn: …`` — ``cache``: keep and
    reuse the result in ``cache_dir`` (None: ``$ANADYN_CACHE_DIR`` or ``~/.cache/anadyn``);
    ``reuse`` (``derive --cache``): when the store has no sealed result, derive reusing cached
    subsystem formulas; either way say on stderr where the equations came from when the block
    ends (not with ``--quiet``); ``forms`` is kept
    for the callers' symmetry (a sealed result holds every form); ``progress``: a
    :class:`anadyn.cli.progress.Progress` naming the stage on stderr.
    """
    from anadyn.cli.progress import Progress

    progress = progress if progress is not None else Progress()
    report = None
    with progress.stage(f"deriving {model.name}"):
        if reuse:
            from anadyn.derivation import derive_with_reuse
            from anadyn.store import Store

            store = Store(cache_dir)
            dyn = store.load_dynamics(model) if cache else None
            if dyn is not None:
                report = f"derivation: {model.name} from the cache ({store.entry(model)})"
            else:
                dyn, reused = derive_with_reuse(model, cache_dir, store=cache)
                report = reused.summary()
        else:
            from anadyn.derivation import derive

            dyn = derive(model, cache=(cache_dir or True) if cache else None)
    yield dyn
    if report is not None:
        progress.note(report)


# -- output ---------------------------------------------------------------------------------------
def non_finite(value, name: str = "") -> list[str]:
    """The names (``H[1][2]``, ``tau[3]``, …) of the non-finite numbers in a nested structure of
    dicts, lists and numbers; 1-based indices, as the paper numbers joints."""
    out: list[str] = []
    if isinstance(value, dict):
        for k, v in value.items():
            out += non_finite(v, f"{name}.{k}" if name else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value, 1):
            out += non_finite(v, f"{name}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        out.append(name)
    return out


def finite_or_null(value):
    """The structure with every non-finite number replaced by None (JSON ``null``)."""
    if isinstance(value, dict):
        return {k: finite_or_null(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_null(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(value) -> str:
    """One JSON object as text: strict JSON (non-finite numbers become ``null``; never the
    ``Infinity``/``NaN`` tokens that JSON does not have)."""
    import json

    return json.dumps(finite_or_null(value), allow_nan=False)


def not_finite_message(names: list[str], hint: str) -> str:
    """The one line for results that overflowed."""
    shown = ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
    return f"not finite (overflow): {shown}; {hint}"
