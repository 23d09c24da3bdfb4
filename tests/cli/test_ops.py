"""``anadyn ops``: the table and the JSON give the programs' own counts, the table in columns."""
import json

from anadyn.cli import main
from anadyn.codegen.c_backend import programs
from tests.conftest import derived


def test_table_and_json_give_the_programs_counts(capsys):
    want = {p.name: p.ops.as_dict() for p in programs(derived("telegin-fig1"))}
    assert main(["ops", "telegin-fig1", "--json", "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out) == want
    assert main(["ops", "telegin-fig1", "--quiet"]) == 0
    head, *rows = capsys.readouterr().out.splitlines()
    assert head.split() == ["function", "mul", "add", "div", "trig", "call"]
    # every column ends where its heading does, the longest name ("tau_derivatives") included
    ends = [head.index(k) + len(k) for k in ("mul", "add", "div", "trig", "call")]
    assert [r.split()[0] for r in rows] == list(want)
    for r in rows:
        name, *counts = r.split()
        assert [int(c) for c in counts] == [want[name][k] for k in ("mul", "add", "div", "trig",
                                                                     "call")]
        assert [r.index(c, e - len(c)) + len(c) for c, e in zip(counts, ends)] == ends
