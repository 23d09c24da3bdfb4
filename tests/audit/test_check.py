"""anadyn audit: each hand-written entry checked against the derivation.

Injected errors (a dropped term, a sign, a swapped index) in otherwise correct entries are found
and the correct ones pass, also when written in a different but equivalent form; the misprints
of the paper's Example 1 are found.
"""
import pytest
import symengine as se

from anadyn.audit import audit, render_markdown, render_text
from anadyn.audit.notation import Notation
from anadyn.symbolic.trig import normal_form

from .helpers import CORRECT, ROOT, write


def test_correct_entries_pass(fig1, tmp_path):
    rep = audit(fig1, write(tmp_path, CORRECT))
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
    rep = audit(fig1, write(tmp_path, text))
    bad = [r for r in rep.results if not r.ok]
    assert [r.entry.label for r in bad] == [entry], render_text(rep)
    r = bad[0]
    nt = Notation(fig1)
    want = se.sympify(diff).xreplace({se.Symbol("mc56"): se.Symbol("mc5") + se.Symbol("mc6")})
    got = se.sympify(str(r.diff))
    # the reported difference is derived − hand, in closed form (names written back out)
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
    rep = audit(fig1, write(tmp_path, text))
    assert rep.ok, render_text(rep)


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
