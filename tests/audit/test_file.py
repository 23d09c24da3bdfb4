"""Reading an audit file: a bad file or entry name is one line naming the file (exit 2)."""
import pytest

from anadyn.audit.file import load_audit
from anadyn.errors import InputError

from .helpers import assert_one_line_error, write


@pytest.mark.parametrize("body,needle", [
    ("  - H_77: 0\n", "entry 'H_77': there is no joint 7"),
    ("  - K_1: 0\n", "entry 'K_1' is not an entry"),
    ("  - F_3: 0\n", "joint 3 is revolute; its drive is M_3"),
])
def test_bad_entry_is_one_line_exit_2(tmp_path, body, needle):
    assert_one_line_error(tmp_path, body, needle)


def test_entries_where_and_title(fig1, tmp_path):
    f = load_audit(write(tmp_path, """
title: by hand
where:
  m_{q4}: m_o4 + m_o5
entries:
  - H[3][3]: 0
  - entry: M_6
    value: I_6^y*domega_6^y
    source: "§2"
"""), fig1)
    assert f.title == "by hand" and f.where == {"mq4": ("m_{q4}", "m_o4 + m_o5")}
    assert [(e.kind, e.index, e.label, e.source) for e in f.entries] == \
        [("H", (2, 2), "H_33", ""), ("Q", (5,), "M_6", "§2")]
    assert {"M6", "Q6"} & f.entries[1].keys == {"M6"}


@pytest.mark.parametrize("text,needle", [
    ("robot: telegin-fig2\nentries: []\n", "written for the robot 'telegin-fig2'"),
    ("entries:\n  - H_11: 0\nextra: 1\n", "unknown key(s) extra"),
    ("where:\n  m_q4: 1\n  mq4: 2\nentries: []\n", "'mq4' is defined twice"),
    ("where: {}\n", "no 'entries'"),
])
def test_bad_files(fig1, tmp_path, text, needle):
    with pytest.raises(InputError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        load_audit(write(tmp_path, text), fig1)
