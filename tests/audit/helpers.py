"""Shared pieces of the audit tests: a correct hand file for telegin-fig1, and the command."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# entries of telegin-fig1 written by hand, all correct (a = m_c5 + m_c6 as in the paper)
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


def write(tmp_path, text, name="hand.yaml"):
    """The audit file ``name`` in ``tmp_path`` with ``text``."""
    p = tmp_path / name
    p.write_text(text)
    return p


def run(*args):
    """``anadyn ARGS`` in a subprocess: (exit status, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "anadyn.cli", *map(str, args)], capture_output=True,
                       text=True, cwd=ROOT, timeout=300)
    return p.returncode, p.stdout, p.stderr


def assert_one_line_error(tmp_path, body, needle):
    """``anadyn audit telegin-fig1`` on a file with the entries ``body`` exits 2 with one line
    naming the file and containing ``needle``."""
    p = write(tmp_path, "where:\n  a: m_c5 + m_c6\nentries:\n" + body)
    rc, out, err = run("audit", "telegin-fig1", p)
    assert rc == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("anadyn: error: ") and str(p) in lines[0]
    assert needle in lines[0], lines[0]
