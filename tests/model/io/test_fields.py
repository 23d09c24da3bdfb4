"""The shared field reader, and the rule that the readers never import each other."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest
import symengine as se

import anadyn.model.io as io_pkg
from anadyn.errors import InputError
from anadyn.model.io import fields as fl

IO_DIR = Path(io_pkg.__file__).resolve().parent


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return out


@pytest.mark.parametrize("module", ["description", "dh", "urdf", "export", "fields"])
def test_io_modules_import_only_fields_and_the_model_layer(module):
    imported = _imports(IO_DIR / f"{module}.py")
    io_mods = {m for m in imported if m.startswith("anadyn.model.io")}
    others = {m for m in io_mods
              if m != "anadyn.model.io" and not m.startswith("anadyn.model.io.fields")}
    assert not others, f"{module} imports {sorted(others)}"
    if module == "fields":
        assert not io_mods
    # nothing below the model layer, and not the entry point
    assert not any(m.startswith(("anadyn.symbolic", "anadyn.dynamics", "anadyn.kinematics",
                                 "anadyn.model.library")) for m in imported)


def test_context_errors_are_one_line_naming_file_body_field():
    ctx = fl.Context("arm.yaml", 2, "elbow")
    with pytest.raises(InputError) as info:
        fl.vector(ctx, [1, "2*", 3], "offset")
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("arm.yaml: body 2 (elbow): field 'offset.y'")
    with pytest.raises(InputError, match=r"field 'joint\.axis': .*zero length"):
        fl.unit(ctx, [0, 0, 0], "joint.axis")
    with pytest.raises(InputError, match=r"unknown field 'mas' \(did you mean 'mass'\?\)"):
        fl.mapping(ctx, {"mas": 1}, ("mass", "com"), "", "a body")


def test_unit_axis_is_exact():
    ctx = fl.Context("<t>")
    assert fl.unit(ctx, "-y", "a") == (0, -1, 0)
    u = fl.unit(ctx, [1, 1, 0], "a")
    assert se.expand(u[0] - se.sqrt(2) / 2) == 0 and u[2] == 0


def test_com_forms():
    ctx = fl.Context("<t>")
    m, l, mc = se.symbols("m l mc")
    f, d = fl.com(ctx, {"direction": "-z", "distance": "l"}, m)
    assert f == (0, 0, -m * l) and d == (0, 0, -l)
    f, d = fl.com(ctx, {"direction": "x", "moment": "mc"}, m)
    assert f == (mc, 0, 0) and se.expand(d[0] - mc / m) == 0
    with pytest.raises(InputError, match="expected a 3-vector"):
        fl.com(ctx, {"direction": "x", "distance": 1}, m, directional=False)


def test_parser_doubles_and_gravity():
    assert fl.from_float(0.1 + 0.2) == se.Rational(3, 10)
    assert fl.float_axis([0.6, 0.8, 0.0]) == (se.Rational(3, 5), se.Rational(4, 5), 0)
    assert fl.parse_gravity("0, 0, -9.81") == (0, 0, se.Rational(-981, 100))
    with pytest.raises(InputError, match="three comma-separated"):
        fl.parse_gravity("1,2")
