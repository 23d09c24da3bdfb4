"""`anadyn derive`: the three forms on stdout, the NumPy/LaTeX/C outputs, the cache, and one-line
errors (exit 2) for bad descriptions."""
import subprocess
import sys
from pathlib import Path

import pytest

from anadyn.cli import main
from tests.cli import run


def test_derive_prints_three_forms():
    rc, out, err = run("derive", "telegin-fig3")
    assert rc == 0, err
    assert "Form 1" in out and "Form 2" in out and "Form 3" in out
    assert "H1_1 = I14y + s2^2*I24a + q4^2*s2^2*mo4" in out
    assert "w3x = c3*w2x - s3*dq2" in out          # a quasi-velocity recursion (1.8)
    rc, out2, _ = run("derive", "telegin-fig3", "--form", "2")
    assert rc == 0 and "Form 1" not in out2 and "Form 2" in out2


GOOD_BODY = """  - joint: {type: revolute, axis: z}
    mass: 2
    com: [0.1, 0, 0]
    inertia: {xx: 0.1, yy: 0.1, zz: 0.1, at: com}
"""


BAD = {
    "yaml-syntax": ("name: x\nbodies: [\n", None, "line"),
    "missing-field": ("name: x\nbodies:\n  - joint: {type: revolute, axis: z}\n", 1, "mass"),
    "joint-type": ("name: x\nbodies:\n  - joint: {type: spherical, axis: z}\n    mass: 1\n", 1,
                   "joint.type"),
    "zero-axis": ("name: x\nbodies:\n  - joint: {type: revolute, axis: [0, 0, 0]}\n    mass: 1\n",
                  1, "joint.axis"),
    "negative-mass": ("name: x\nbodies:\n" + GOOD_BODY
                      + "  - joint: {type: prismatic, axis: x}\n    mass: -3\n", 2, "mass"),
    "impossible-inertia": ("name: x\nbodies:\n  - joint: {type: revolute, axis: z}\n    mass: 1\n"
                           "    inertia: {xx: 1, yy: 1, zz: 5, at: com}\n", 1, "inertia"),
    "malformed-expr": ("name: x\nbodies:\n  - joint: {type: revolute, axis: z}\n    mass: m1*(2\n",
                       1, "mass"),
    "code-injection": ("name: x\nbodies:\n  - joint: {type: revolute, axis: z}\n"
                       "    mass: \"__import__('os').system('touch /tmp/anadyn_pwned')\"\n",
                       1, "mass"),
    "empty-bodies": ("name: x\nbodies: []\n", None, "bodies"),
    "vector-length": ("name: x\nbodies:\n  - joint: {type: revolute, axis: z}\n    mass: 1\n"
                      "    offset: [0, 1]\n", 1, "offset"),
    "unknown-key": ("name: x\nbodies:\n  - joint: {type: revolute, axis: z}\n    mass: 1\n"
                    "    colour: red\n", 1, "colour"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_one_clear_line(case, tmp_path):
    text, body, field = BAD[case]
    f = tmp_path / f"{case}.yaml"
    f.write_text(text)
    rc, out, err = run("derive", f)
    assert rc == 2, (out, err)
    assert "Traceback" not in err and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(f) in lines[0]
    if body is not None:
        assert f"body {body}" in lines[0]
    assert field in lines[0]
    assert not Path("/tmp/anadyn_pwned").exists()


def test_python_output_is_standalone_and_deterministic(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    assert run("derive", "telegin-fig3", "--python", a)[0] == 0
    assert run("derive", "telegin-fig3", "--python", b)[0] == 0
    assert a.read_bytes() == b.read_bytes()
    code = ("import sys, numpy as np; sys.modules.pop('anadyn', None); "
            "sys.path = [p for p in sys.path "
            "if 'anadyn' not in p and p not in ('', '.')]; import importlib.util as u; "
            f"s = u.spec_from_file_location('m', r'{a}'); m = u.module_from_spec(s); "
            "s.loader.exec_module(m); assert 'anadyn' not in sys.modules; "
            "print(m.H(np.zeros((3, 4))).shape)")
    p = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True,
                       cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "(3, 4, 4)"


def test_derive_with_cache_reports_reuse_and_prints_the_same(tmp_path):
    cache = tmp_path / "cache"
    rc, out1, err1 = run("derive", "telegin-fig1", "--cache-dir", cache)
    assert rc == 0 and "reuse:" in err1
    rc, out2, err2 = run("derive", "telegin-fig2", "--cache-dir", cache)
    assert rc == 0 and "from the cache" in err2 and "telegin-fig1" in err2
    rc, fresh, _ = run("derive", "telegin-fig2")
    assert out2 == fresh


def test_c_extras_needs_c(tmp_path, capsys):
    assert main(["derive", "telegin-fig1", "--c-extras"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--c-extras" in err and "--c DIR" in err
    assert main(["derive", "telegin-fig1", "--c", str(tmp_path), "--c-extras", "--form", "1"]) == 0
    assert "Ek" in (tmp_path / "anadyn_telegin_fig1.h").read_text()


def test_no_cache_contradicts_cache(tmp_path, capsys):
    for extra in (["--cache"], ["--cache-dir", str(tmp_path)]):
        assert main(["derive", "telegin-fig1", "--no-cache"] + extra) == 2
        assert "contradict" in capsys.readouterr().err
