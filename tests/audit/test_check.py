"""anadyn audit: hand-written equations checked against the derivation.

Injected errors (a dropped term, a sign, a swapped index) in otherwise correct entries are found
and the correct ones pass, also when written in a different but equivalent form; unknown
symbols are one-line errors (exit 2); the published report of the paper's examples is what
docs/make_audit.py generates now.
"""
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest
import symengine as se

from anadyn import derive, load
from anadyn.errors import InputError
from anadyn.verify.proofs import Prover
from anadyn.audit import audit, render_markdown, render_text
from anadyn.audit.notation import Notation
from anadyn.audit.tokens import canonical, translate

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fig1():
    return derive(load("telegin-fig1"))


@pytest.fixture(scope="module")
def fig2():
    return derive(load("telegin-fig2"))


def _file(tmp_path, text, name="hand.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


CORRECT = """
where:
  a: m_c5 + m_c6
entries:
  - H_11: m_1
  - H_13: a*y_5^x
  - H_23: -a*y_5^z
  - H_33: I_36^y + I_56^a*s_5^2
  - H_55: I_56^z
  - H_45: -a*s_5
  - h_1: a*(y_5^z*(dq5^2 + dq3^2) - 2*x_5^x*dq3*dq5)
  - h_5: (I_6^y*dq6 - I_56^a*c_5*dq3)*s_5*dq3
  - G_5: a*g*s_5
  - M_6: I_6^y*domega_6^y
"""


def test_correct_entries_pass(fig1, tmp_path):
    rep = audit(fig1, _file(tmp_path, CORRECT))
    assert rep.ok, render_text(rep)
    assert all(r.symbolic == "equal" and r.numeric_error < 1e-9 for r in rep.results)


@pytest.mark.parametrize("entry,wrong,diff", [
    ("H_33", "I_36^y", "s5**2*I56a"),                         # a dropped term
    ("H_23", "a*y_5^z", "-2*mc56*y5z"),                       # a sign
    ("H_13", "a*y_5^z", "mc56*y5x - mc56*y5z"),               # a swapped index (x <-> z)
    ("h_1", "a*(y_5^z*(dq5^2 + dq3^2) - 2*x_5^z*dq3*dq5)",    # a swapped index in h
     "-2*dq3*dq5*mc56*x5x + 2*dq3*dq5*mc56*x5z"),
    ("h_5", "(I_6^y*dq6 - I_5^a*c_5*dq3)*s_5*dq3", "-s5*c5*I6a*dq3**2"),   # the paper's h_5
])
def test_injected_errors_are_found(fig1, tmp_path, entry, wrong, diff):
    text = CORRECT.replace(next(l for l in CORRECT.splitlines() if l.strip().startswith(
        f"- {entry}:")), f"  - {entry}: {wrong}")
    rep = audit(fig1, _file(tmp_path, text))
    bad = [r for r in rep.results if not r.ok]
    assert [r.entry.label for r in bad] == [entry], render_text(rep)
    r = bad[0]
    nt = Notation(fig1)
    want = se.sympify(diff).xreplace({se.Symbol("mc56"): se.Symbol("mc5") + se.Symbol("mc6")})
    got = se.sympify(str(r.diff))
    # the reported difference is derived − hand, in closed form (names written back out)
    from anadyn.symbolic.trig import normal_form
    w = lambda e: normal_form(se.expand(_expand_names(e, nt)), nt.pairs)  # noqa: E731
    assert w(got) == w(want), (r.diff, diff)
    assert r.message and r.corrected is not None
    assert "derived - hand" in render_text(rep)


def _expand_names(e, nt):
    sub = {}
    for s in se.sympify(e).free_symbols:
        m = nt.meaning(str(s))
        if m is not None and str(s) not in nt.params:
            sub[s] = m
    return se.sympify(e).xreplace(sub)


def test_equivalent_forms_pass(fig1, tmp_path):
    text = r"""
where:
  a: mc5 + mc6
entries:
  - H_33: I_34^y + I_56^z*s_5^2 + I_56^y*(1 - s5**2)      # I56y*c5^2 written with 1 - s5^2
  - H[3][3]: I3y + I4y + (I5z + I6z)*s5**2 + (I5y + I6y)*c5**2
  - H_55: I5z + I6z
  - H_{5,5}: I_{56}^{z}
  - H_15: -a*sin(q3)*cos(q5)
  - h_4: -a*c_5*\dot{q}_5^2
  - h_6: -I_6^y*\dot q_5*\omega_5^x
  - h_1: -a*(2*c_3*dq5*w5y + x5z*w5y*w5x - y5z*(dq5^2 + \omega_5^{x2}))
  - G_4: -m_g4
  - G_5: a*g*x_5^y
"""
    rep = audit(fig1, _file(tmp_path, text))
    assert rep.ok, render_text(rep)


def test_relative_direction_cosines_and_quasi_velocities(fig1, fig2):
    nt = Notation(fig2)
    s3, c3 = nt.trig[3]
    s5, c5 = nt.trig[5]
    assert se.expand(nt.meaning(canonical("x_51^z")) + s3 * c5) == 0      # the paper's -s3 c5
    assert se.expand(nt.meaning(canonical("y_{5,1}^{z}")) - s3 * s5) == 0
    assert se.expand(nt.meaning("x51x") - c3 * c5) == 0
    # the quasi-velocities computed from the frames equal anadyn's named ones
    n1 = Notation(fig1)
    for name in ("w5x", "w5y", "w6x", "w6y", "w6z", "dw6z"):
        d = next(d for d in fig1.defs if d.name == name)
        assert se.expand(Prover(fig1).written(d.symbol) - n1.meaning(name)) == 0, name
    text, toks = translate(r"a*x_{51}^{z}*\dot q_3^2 + \omega_5^{x2} - s5^2")
    assert "**2" in text and len(toks) == 5
    assert {t.key for t in toks.values()} == {"a", "x51z", "dq3", "omega5x", "s5"}


def test_gyroscopic_set(fig1, tmp_path):
    ok = audit(fig1, _file(tmp_path, """
entries:
  - g_3: (I_56^a*c_5*dq3 - I_6^y*dq6)*s_5*dq5
  - g_5: (I_6^y*dq6 - I_56^a*c_5*dq3)*s_5*dq3
  - h_5: g_5
"""))
    assert ok.ok and ok.gyro.status == "right"
    bad = audit(fig1, _file(tmp_path, """
entries:
  - g_3: (I_56^a*c_5*dq3 - I_6^y*dq6)*s_5*dq5
  - g_5: (I_6^y*dq6 - I_5^a*c_5*dq3)*s_5*dq3
  - h_5: g_5
"""))
    assert bad.gyro.status == "wrong" and "g_5" in bad.gyro.corrections
    assert [r.entry.label for r in bad.results if not r.ok] == ["g_5", "h_5"]


def test_paper_findings(fig1):
    rep = audit(fig1, ROOT / "examples" / "telegin2022" / "fig1.yaml")
    by = {}
    for r in rep.results:
        by.setdefault((r.entry.label, r.entry.source), r)
    H55 = by[("H_55", "§2.3, matrix H")]
    assert not H55.ok and str(H55.diff) == "I56y" and str(H55.corrected) == "I56z"
    assert by[("H_33", "§2.3, matrix H")].ok
    assert not by[("h_5", "§2.4, h_5 (final)")].ok
    assert by[("h_5", "§2.4, h_5, step 3")].ok
    assert rep.gyro.status == "wrong" and "g_5" in rep.gyro.corrections
    md = render_markdown(rep)
    assert "I_{56}^{z}" in md and "| $H_{55}$ |" in md


def run(*args):
    p = subprocess.run([sys.executable, "-m", "anadyn.cli", *map(str, args)], capture_output=True,
                       text=True, cwd=ROOT, timeout=300)
    return p.returncode, p.stdout, p.stderr


@pytest.mark.parametrize("body,needle", [
    ("  - H_13: a*y_7^x\n", "entry 'H_13': unknown symbol 'y_7^x': there is no frame 7"),
    ("  - H_13: b*y_5^x\n", "entry 'H_13': unknown symbol 'b'"),
    ("  - H_77: 0\n", "entry 'H_77': there is no joint 7"),
    ("  - K_1: 0\n", "entry 'K_1' is not an entry"),
    ("  - F_3: 0\n", "joint 3 is revolute; its drive is M_3"),
    ("  - H_13: a*y_5^x +\n", "H_13"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, body, needle):
    p = _file(tmp_path, "where:\n  a: m_c5 + m_c6\nentries:\n" + body)
    rc, out, err = run("audit", "telegin-fig1", p)
    assert rc == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("anadyn: error: ") and str(p) in lines[0]
    assert needle in lines[0], lines[0]


def test_unknown_symbol_in_where_and_cycles(fig1, tmp_path):
    with pytest.raises(InputError, match="where: a: unknown symbol 'm_x5'"):
        audit(fig1, _file(tmp_path, "where:\n  a: m_x5\nentries:\n  - H_11: m_1\n"))
    with pytest.raises(InputError, match="in terms of itself"):
        audit(fig1, _file(tmp_path, "where:\n  a: 2*b\n  b: a\nentries:\n  - H_11: a\n"))


def test_cli_text_json_markdown(tmp_path):
    p = _file(tmp_path, CORRECT.replace("H_55: I_56^z", "H_55: I_56^a"))
    md = tmp_path / "report.md"
    rc, out, err = run("audit", "telegin-fig1", p, "--json", "--markdown", md)
    assert rc == 1, err
    data = json.loads(out)
    assert data["wrong"] == 1 and data["right"] == 9
    e = next(x for x in data["entries"] if x["status"] == "wrong")
    assert e["entry"] == "H_55" and e["difference"] == "I56y" and e["derived_latex"] == \
        "I_{56}^{z}"
    assert "$H_{55}$" in md.read_text()
    rc, out, _ = run("audit", "telegin-fig1", _file(tmp_path, CORRECT, "ok.yaml"))
    assert rc == 0 and "10 right, 0 wrong" in out


def test_published_report_is_reproducible():
    spec = importlib.util.spec_from_file_location("make_audit", ROOT / "docs" / "make_audit.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page = mod.build_page()
    assert (ROOT / "docs" / "telegin2022-audit.md").read_text(encoding="utf-8") == page, \
        "docs/telegin2022-audit.md is out of date: run docs/make_audit.py"
