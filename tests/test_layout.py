"""The layout: every import points down the pipeline, function-level imports included.

model → symbolic → kinematics → dynamics → derivation (its store, its second process) → codegen →
numeric → verify → audit → cli.  ``anadyn/__init__.py`` (the public API, imports inside its
functions) and the bottom modules ``errors`` and ``files`` are the exceptions by design.
"""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).parent.parent / "anadyn"
LAYERS = ["errors", "files", "model", "symbolic", "kinematics", "dynamics", "derivation",
          "codegen", "numeric", "verify", "audit", "cli"]
# the store of sealed results and the second process of a derivation live with the driver
SAME = {"store": "derivation", "aside": "derivation"}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "anadyn" or len(parts) < 2:
        return None
    return SAME.get(parts[1], parts[1])


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.lineno, node.module
            for a in node.names:              # "from anadyn import derive" names a module too
                if node.module == "anadyn":
                    yield node.lineno, f"anadyn.{a.name}"
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        name = ".".join(rel.parts)
        if name.endswith(".__init__"):
            name = name[: -len(".__init__")]
        if name == "anadyn":
            continue
        yield name, path


def test_every_module_has_a_layer():
    for name, _ in _modules():
        assert _layer(name) in LAYERS, f"{name}: not in a layer of the pipeline"


@pytest.mark.parametrize("name,path", list(_modules()), ids=[n for n, _ in _modules()])
def test_imports_point_down_the_pipeline(name, path):
    mine = LAYERS.index(_layer(name))
    bad = []
    for line, mod in _imports(path):
        other = _layer(mod)
        if other is None or other not in LAYERS:
            continue
        if LAYERS.index(other) > mine:
            bad.append(f"{path.name}:{line} imports {mod} ({other} is after {_layer(name)})")
    assert not bad, "\n".join(bad)

