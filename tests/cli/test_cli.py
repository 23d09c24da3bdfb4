"""The command-line contract: outputs, exit statuses, and one-line errors for bad input."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from anadyn import load
from anadyn.numeric import reference as ref


def run(*args, cwd=None):
    p = subprocess.run([sys.executable, "-m", "anadyn.cli", *map(str, args)], capture_output=True,
                       text=True, cwd=cwd, timeout=300)
    return p.returncode, p.stdout, p.stderr


def test_list():
    rc, out, _ = run("list")
    assert rc == 0
    for name in ("telegin-fig1", "telegin-fig2", "telegin-fig3"):
        assert name in out


def test_derive_prints_three_forms():
    rc, out, err = run("derive", "telegin-fig3")
    assert rc == 0, err
    assert "Form 1" in out and "Form 2" in out and "Form 3" in out
    assert "H1_1 = I14y + s2^2*I24a + q4^2*s2^2*mo4" in out
    assert "w3x = c3*w2x - s3*dq2" in out          # a quasi-velocity recursion (1.8)
    rc, out2, _ = run("derive", "telegin-fig3", "--form", "2")
    assert rc == 0 and "Form 1" not in out2 and "Form 2" in out2


def test_eval_json_agrees_with_reference():
    q, dq, ddq = [0.1, -0.4, 0.7, 0.2], [0.3, 1.1, -0.8, 0.5], [1.0, -2.0, 0.5, 0.3]
    rc, out, err = run("eval", "telegin-fig3", "--q", ",".join(map(str, q)), "--dq",
                       ",".join(map(str, dq)), "--ddq", ",".join(map(str, ddq)),
                       "--param", "mo4=3.5", "--json")
    assert rc == 0, err
    res = json.loads(out)
    model = load("telegin-fig3")
    nm = model.numeric({"mo4": 3.5})
    assert np.allclose(res["tau"], ref.rnea(nm, np.array(q), np.array(dq), np.array(ddq)),
                       rtol=1e-12, atol=1e-12)
    assert np.allclose(res["H"], ref.mass_matrix(nm, np.array(q)), rtol=1e-12, atol=1e-12)
    assert np.allclose(res["G"], ref.gravity_forces(nm, np.array(q)), rtol=1e-12, atol=1e-12)
    assert np.allclose(res["h"], ref.bias(nm, np.array(q), np.array(dq)), rtol=1e-12, atol=1e-12)


def test_eval_defaults_to_zero_velocities():
    rc, out, _ = run("eval", "telegin-fig1", "--q", "0,0,0.3,0.1,0.2,0.4", "--json")
    res = json.loads(out)
    assert rc == 0 and np.allclose(res["h"], 0) and np.allclose(res["tau"], res["G"])


def test_verify_passes():
    rc, out, err = run("verify", "telegin-fig2", "--states", "20")
    assert rc == 0, out + err
    assert "verification passed" in out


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
                       "    mass: \"__import__('os').system('touch /tmp/anadyn_pwned')\"\n", 1, "mass"),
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


def test_unknown_symbol_without_value_at_eval(tmp_path):
    f = tmp_path / "sym.yaml"
    f.write_text("name: sym\nbodies:\n  - joint: {type: revolute, axis: z}\n    mass: m1\n"
                 "    com: {direction: x, distance: l1}\n")
    rc, _, err = run("eval", f, "--q", "0.1")
    assert rc == 2 and "Traceback" not in err
    assert "no value" in err and "--param" in err
    rc, out, err = run("eval", f, "--q", "0.1", "--param", "m1=2", "--param", "l1=0.5",
                       "--param", "g=9.81", "--json")
    assert rc == 0, err
    assert json.loads(out)["G"][0] == pytest.approx(2 * 9.81 * 0.5 * np.cos(0.1), rel=1e-12)


@pytest.mark.parametrize("args,needle", [
    (["eval", "telegin-fig3", "--q", "1,2"], "--q expects 4"),
    (["eval", "telegin-fig3", "--q", "1,2,x,4"], "not a number"),
    (["eval", "telegin-fig3", "--q", "0,0,0,0", "--param", "nosuch=1"], "no parameter"),
    (["derive", "no-such-robot"], "unknown robot"),
    (["derive", "missing.yaml"], "no such file"),
    (["derive", "telegin-fig1", "--form", "5"], "--form"),
])
def test_bad_command_line(args, needle):
    rc, out, err = run(*args)
    assert rc == 2 and "Traceback" not in err and needle in err, err


def test_python_output_is_standalone_and_deterministic(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    assert run("derive", "telegin-fig3", "--python", a)[0] == 0
    assert run("derive", "telegin-fig3", "--python", b)[0] == 0
    assert a.read_bytes() == b.read_bytes()
    code = ("import sys, numpy as np; sys.modules.pop('anadyn', None); sys.path = [p for p in sys.path "
            "if 'anadyn' not in p and p not in ('', '.')]; import importlib.util as u; "
            f"s = u.spec_from_file_location('m', r'{a}'); m = u.module_from_spec(s); "
            "s.loader.exec_module(m); assert 'anadyn' not in sys.modules; "
            "print(m.H(np.zeros((3, 4))).shape)")
    p = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True,
                       cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "(3, 4, 4)"


DATA = Path(__file__).parent.parent / "model" / "data"


def test_eval_energy_and_reactions_keys():
    rc, out, err = run("eval", "alyushin-rrh", "--q", "0.1,0.2,0.3", "--dq", "1,2,3", "--ddq",
                       "0.5,0,-1", "--energy", "--reactions", "--json")
    assert rc == 0, err
    res = json.loads(out)
    assert {"Ek", "Ep", "power", "reactions"} <= set(res)
    assert res["power"] == pytest.approx(np.dot(res["tau"], [1, 2, 3]), rel=1e-12)
    assert len(res["reactions"]) == 3 and set(res["reactions"][0]) == {"F", "M"}


def test_urdf_chain_options_and_float_model_verifies():
    """A URDF with rotations that are not multiples of 90°: the symbolic proofs accept rounding
    residues only; --tip chooses the chain of a tree; --gravity replaces URDF's default."""
    rc, out, err = run("verify", DATA / "chain_fixed_rpy.urdf", "--states", "10")
    assert rc == 0, out + err
    from anadyn.model.library import load_robot

    N = load_robot(str(DATA / "branching.urdf"), tip="finger_a").N
    rc, out, err = run("eval", DATA / "branching.urdf", "--tip", "finger_a", "--q",
                       ",".join(["0.2"] * N), "--gravity", "0,0,-1.62", "--json")
    assert rc == 0, err
    nm = load_robot(str(DATA / "branching.urdf"), tip="finger_a", gravity="0,0,-1.62").numeric()
    assert np.allclose(json.loads(out)["G"], ref.gravity_forces(nm, np.full(N, 0.2)),
                       rtol=1e-12, atol=1e-12)
    rc, _, err = run("derive", DATA / "branching.urdf")
    assert rc == 2 and "--tip" in err and "Traceback" not in err


def test_unknown_option_is_a_usage_error():
    rc, out, err = run("verify", "telegin-fig1", "--no-such-option")
    assert rc == 2 and "Traceback" not in err and "no-such-option" in err


def test_verify_failure_exits_nonzero(monkeypatch, capsys):
    """A failed check makes `verify` exit 1 (in-process, with one check forced to fail)."""
    import anadyn.cli as cli
    import anadyn.verify.checks as checks

    orig = checks.numeric_checks

    def failing(*a, **k):
        out = orig(*a, **k)
        out[0].error = 1.0
        return out

    monkeypatch.setattr(checks, "numeric_checks", failing)
    assert cli.main(["verify", "telegin-fig3", "--states", "5"]) == 1
    assert "verification FAILED" in capsys.readouterr().out


def test_derive_with_cache_reports_reuse_and_prints_the_same(tmp_path):
    cache = tmp_path / "cache"
    rc, out1, err1 = run("derive", "telegin-fig1", "--cache-dir", cache)
    assert rc == 0 and "reuse:" in err1
    rc, out2, err2 = run("derive", "telegin-fig2", "--cache-dir", cache)
    assert rc == 0 and "from the cache" in err2 and "telegin-fig1" in err2
    rc, fresh, _ = run("derive", "telegin-fig2")
    assert out2 == fresh
