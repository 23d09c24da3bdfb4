"""``anadyn ops``: the table and the JSON give the programs' own counts, the table in columns,
a program for 16 vector registers in a row of its own."""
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


def test_a_program_for_16_registers_has_a_row_of_its_own(capsys):
    dyn = derived("puma560")
    narrow = dyn.narrow_program("tau_derivatives")
    assert main(["ops", "puma560", "--json", "--quiet"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["tau_derivatives"] == dyn.program("tau_derivatives").ops.as_dict()
    assert table["tau_derivatives (16 registers)"] == narrow.ops.as_dict()
    assert list(table)[-1] == "tau_derivatives (16 registers)"
    assert main(["ops", "puma560", "--quiet"]) == 0
    last = capsys.readouterr().out.splitlines()[-1]
    assert last.split()[:3] == ["tau_derivatives", "(16", "registers)"]
    assert [int(c) for c in last.split()[3:5]] == [narrow.ops.mul, narrow.ops.add]
