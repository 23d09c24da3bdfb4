"""``anadyn list``: the built-in robots, one per line (name and title).

The built-in robots are the YAML descriptions in ``anadyn/model/robots/`` (a robot's name is its
file stem, as :func:`anadyn.model.library.list_robots` has it).  This command reads only their
titles, with PyYAML, and imports nothing of the model package (SymEngine, NumPy), so that it
answers at once.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path


def robots_folder() -> Path:
    """``anadyn/model/robots``, found without importing :mod:`anadyn.model`."""
    spec = importlib.util.find_spec("anadyn.model")
    return Path(next(iter(spec.submodule_search_locations))) / "robots"


def builtin_robots() -> list[tuple[str, str]]:
    """``(name, title)`` of every built-in robot, sorted by name; the title on one line (the
    name when a description has none)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    out = []
    for path in sorted(robots_folder().glob("*.yaml")):
        try:
            data = yaml.load(path.read_text(encoding="utf-8"), Loader=loader)  # noqa: S506
        except yaml.YAMLError:
            data = None
        title = data.get("title") if isinstance(data, dict) else None
        out.append((path.stem, " ".join(str(title).split()) if title else path.stem))
    return sorted(out)


def command() -> None:
    """The built-in robots."""
    import typer

    for name, title in builtin_robots():
        typer.echo(f"{name:16s} {title}")
