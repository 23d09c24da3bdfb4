"""Built-in robots and the one entry point that loads any robot by name or path.

The built-in robots are the YAML descriptions in ``anadyn/model/robots/`` (formal descriptions
or DH tables); a robot's name is its file stem (and the ``name`` field inside it).
:func:`load_robot` also takes a path: the loader is picked by the file suffix from
:data:`LOADERS` (``.yaml``/``.yml``: :func:`load_yaml`, which reads a formal description with
:mod:`anadyn.model.io.description` or a DH table with :mod:`anadyn.model.io.dh`; ``.urdf``:
:func:`anadyn.model.io.urdf.load_urdf`).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable

from anadyn.errors import InputError
from anadyn.model.io.description import model_from_dict
from anadyn.model.io.dh import is_dh, model_from_dh
from anadyn.model.io.fields import parse_gravity, parse_yaml_text, read_yaml
from anadyn.model.model import Model

ROBOTS_DIR = Path(__file__).resolve().parent / "robots"


def model_from_data(data: Any, source: str = "<model>") -> Model:
    """The Model of the data of a YAML description: a DH table (a ``dh`` key and no ``bodies``)
    or the formal description."""
    if is_dh(data) and "bodies" not in data:
        return model_from_dh(data, source)
    return model_from_dict(data, source)


def load_yaml(path_or_text: str | os.PathLike, *, source: str | None = None) -> Model:
    """Load a formal description or a DH table from a file path or from YAML text.

    A :class:`os.PathLike`, or a one-line string ending in ``.yaml``/``.yml`` or naming an
    existing file, is read as a file (``Model.source`` = the path); anything else is YAML text
    (``Model.source`` = ``source`` or ``"<string>"``).
    """
    data, src = read_yaml(path_or_text, source)
    return model_from_data(data, src)


def _load_urdf(path, **kw) -> Model:
    from anadyn.model.io.urdf import load_urdf

    return load_urdf(path, **kw)


#: Description loaders by file suffix: ``loader(path, **kw) -> Model``.
LOADERS: dict[str, Callable[..., Model]] = {
    ".yaml": load_yaml,
    ".yml": load_yaml,
    ".urdf": _load_urdf,
}
#: Loaders that take the chain options ``base`` and ``tip`` (the others refuse them).
CHAIN_LOADERS = {".urdf"}


def register_loader(suffix: str, loader: Callable[..., Model]) -> None:
    """Make :func:`load_robot` read files ending in ``suffix`` (e.g. ``".urdf"``) with
    ``loader``."""
    LOADERS[suffix.lower() if suffix.startswith(".") else "." + suffix.lower()] = loader


def _builtin_files() -> dict[str, Path]:
    return {p.stem: p for p in sorted(ROBOTS_DIR.glob("*.yaml"))}


def list_robots() -> list[tuple[str, str]]:
    """The built-in robots as ``(name, title)`` pairs, sorted by name."""
    out = []
    for name, path in _builtin_files().items():
        data = parse_yaml_text(path.read_text(encoding="utf-8"), str(path))
        title = data.get("title") if isinstance(data, dict) else None
        out.append((name, " ".join(str(title).split()) if title else name))
    return sorted(out)


def robot_path(name: str) -> Path:
    """The description file of the built-in robot ``name``."""
    files = _builtin_files()
    if name not in files:
        known = ", ".join(files) or "(none)"
        raise InputError(f"unknown robot '{name}'; built-in robots: {known} "
                         "(or give a path to a .yaml description)", source=None)
    return files[name]


def load_robot(name_or_path: str | os.PathLike, *, base: str | None = None,
               tip: str | None = None, gravity=None, **kw) -> Model:
    """Load a built-in robot by name, or a description file by path (picked by its suffix).

    ``base``, ``tip``: link names choosing the chain of a URDF tree (URDF only);
    ``gravity``: the gravity vector in the base frame, ``"gx,gy,gz"`` or a 3-sequence of numbers
    or expressions, replacing the description's (for URDF, whose default is [0, 0, -9.81]).
    A missing file gives InputError "no such file"; an unknown name lists the built-ins.
    Other keyword arguments go to the loader (for YAML: ``source``).
    """
    if isinstance(name_or_path, os.PathLike):
        return _load_path(Path(name_or_path), base, tip, gravity, **kw)
    if not isinstance(name_or_path, str) or not name_or_path.strip():
        raise InputError(f"expected a robot name or a path, got {name_or_path!r}")
    text = name_or_path.strip()
    suffix = Path(text).suffix.lower()
    if suffix in LOADERS or os.sep in text or "/" in text:
        return _load_path(Path(text), base, tip, gravity, **kw)
    if text in _builtin_files():
        _no_chain(base, tip, text)
        return _with_gravity(load_yaml(robot_path(text), **kw), gravity)
    if Path(text).is_file():
        return _load_path(Path(text), base, tip, gravity, **kw)
    robot_path(text)   # raises: unknown robot, with the list of built-ins
    raise AssertionError("unreachable")  # pragma: no cover


def _no_chain(base, tip, what) -> None:
    if base is not None or tip is not None:
        raise InputError("--base and --tip choose the chain of a URDF tree; "
                         f"{what} is not a URDF file", source=str(what))


def _with_gravity(model: Model, gravity) -> Model:
    if gravity is None:
        return model
    import dataclasses

    return dataclasses.replace(model, gravity=parse_gravity(gravity, model.source))


def _load_path(path: Path, base=None, tip=None, gravity=None, **kw) -> Model:
    suffix = path.suffix.lower()
    loader = LOADERS.get(suffix)
    if loader is None:
        known = ", ".join(sorted(LOADERS))
        raise InputError(f"unknown description format '{suffix or path.name}'; "
                         f"expected a file ending in {known}", source=str(path))
    if suffix in CHAIN_LOADERS:
        return loader(path, base=base, tip=tip, gravity=gravity, **kw)
    _no_chain(base, tip, path)
    return _with_gravity(loader(path, **kw), gravity)   # each loader reports a missing file
