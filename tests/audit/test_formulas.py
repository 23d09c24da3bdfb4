"""Reading hand formulas: unknown symbols, unreadable text and cycles are one-line errors."""
import pytest

from anadyn.audit import audit
from anadyn.errors import InputError

from .helpers import assert_one_line_error, write


@pytest.mark.parametrize("body,needle", [
    ("  - H_13: a*y_7^x\n", "entry 'H_13': unknown symbol 'y_7^x': there is no frame 7"),
    ("  - H_13: b*y_5^x\n", "entry 'H_13': unknown symbol 'b'"),
    ("  - H_13: a*y_5^x +\n", "H_13"),
])
def test_bad_formula_is_one_line_exit_2(tmp_path, body, needle):
    assert_one_line_error(tmp_path, body, needle)


def test_unknown_symbol_in_where_and_cycles(fig1, tmp_path):
    with pytest.raises(InputError, match="where: a: unknown symbol 'm_x5'"):
        audit(fig1, write(tmp_path, "where:\n  a: m_x5\nentries:\n  - H_11: m_1\n"))
    with pytest.raises(InputError, match="in terms of itself"):
        audit(fig1, write(tmp_path, "where:\n  a: 2*b\n  b: a\nentries:\n  - H_11: a\n"))
