"""The text backend (``anadyn derive``): named quantities in dependency order."""
import re

import pytest

from anadyn.codegen import text
from anadyn.model.library import list_robots
from tests.conftest import derived

NAME = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


def _used_before_defined(rendered: str, params) -> list[str]:
    """Names used on a definition line of a form before the line that defines them."""
    bad = []
    for form in rendered.split("\n\nForm ")[0:]:
        defined = set()
        defining = {ln.split(" = ", 1)[0].strip() for ln in form.splitlines()
                    if ln.startswith("  ") and " = " in ln and not ln.startswith("  #")}
        for ln in form.splitlines():
            if not ln.startswith("  ") or " = " not in ln or ln.startswith("  #"):
                continue
            name, rhs = ln.strip().split(" = ", 1)
            for used in NAME.findall(rhs.split("#")[0]):
                if used in defining and used not in defined and used != name:
                    bad.append(f"{name} uses {used} before its line")
            defined.add(name)
    return bad


@pytest.mark.parametrize("robot", [n for n, _ in list_robots()])
def test_definitions_are_printed_before_they_are_used(robot):
    dyn = derived(robot)
    assert _used_before_defined(text.render(dyn), dyn.params) == []


def test_a_kind_that_needs_a_later_kind_is_continued():
    """UR5: s234 = c4 s23 + s4 z3z is a sine that needs the direction cosine z3z."""
    out = text.render(derived("ur5"), ("2",))
    lines = out.splitlines()
    z3z = next(i for i, ln in enumerate(lines) if ln.startswith("  z3z = "))
    s234 = next(i for i, ln in enumerate(lines) if ln.startswith("  s234 = "))
    assert z3z < s234
    assert "  # sines and cosines (continued)" in lines[z3z:s234]
