"""`anadyn eval`: H, h, G, tau from the derived equations; strict JSON; readable text; non-finite
results are one-line errors."""
import json

import numpy as np
import pytest

from anadyn import load
from anadyn.cli import main
from anadyn.numeric import reference as ref
from tests.cli import run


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


def test_eval_energy_and_reactions_keys():
    rc, out, err = run("eval", "alyushin-rrh", "--q", "0.1,0.2,0.3", "--dq", "1,2,3", "--ddq",
                       "0.5,0,-1", "--energy", "--reactions", "--json")
    assert rc == 0, err
    res = json.loads(out)
    assert {"Ek", "Ep", "power", "reactions"} <= set(res)
    assert res["power"] == pytest.approx(np.dot(res["tau"], [1, 2, 3]), rel=1e-12)
    assert len(res["reactions"]) == 3 and set(res["reactions"][0]) == {"F", "M"}


def _strict(text):
    """json.loads that refuses the Infinity/NaN tokens (not JSON)."""
    def refuse(token):
        raise ValueError(f"not JSON: {token}")
    return json.loads(text, parse_constant=refuse)


def test_non_finite_is_one_line_exit_2():
    """--q 1e308 overflows H, G and tau: one line naming them, exit 2, no RuntimeWarning."""
    rc, out, err = run("eval", "telegin-fig3", "--q", "1e308,1,1,1e308")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "RuntimeWarning" not in err, err
    assert err.startswith("anadyn: error: not finite (overflow): ")
    assert "tau[1]" in err and "G[2]" in err and "H[1][1]" in err and "tau[3]" not in err


def test_non_finite_json_is_strict_json(capsys):
    assert main(["eval", "telegin-fig3", "--q", "0,1,1,1", "--param", "mo4=1e308",
                 "--energy", "--json"]) == 2
    cap = capsys.readouterr()
    res = _strict(cap.out)
    assert "Infinity" not in cap.out and "NaN" not in cap.out
    assert res["tau"][1] is None and res["tau"][0] == 0.0 and "tau[2]" in res["error"]
    assert cap.err.strip() == "anadyn: error: " + res["error"]


def test_json_of_large_finite_numbers(capsys):
    assert main(["eval", "telegin-fig3", "--q", "0,1,1,1e150", "--json"]) == 0
    res = _strict(capsys.readouterr().out)
    assert "error" not in res and np.isfinite(res["tau"]).all() and abs(res["H"][0][0]) > 1e299


def test_text_output_is_labelled(capsys):
    q, dq, ddq = "0.1,0.2,0.3", "1,2,3", "0.5,0,-1"
    assert main(["eval", "alyushin-rrh", "--q", q, "--dq", dq, "--ddq", ddq, "--energy",
                 "--reactions", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert main(["eval", "alyushin-rrh", "--q", q, "--dq", dq, "--ddq", ddq, "--energy",
                 "--reactions"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "H ="
    H = np.array([[float(x) for x in ln.replace("[", " ").replace("]", " ").split()]
                  for ln in lines[1:4]])
    assert np.allclose(H, res["H"], rtol=1e-5, atol=1e-6)
    for k in ("h", "G", "tau"):
        assert any(ln.startswith(f"{k:5s} = [") for ln in lines), k
    assert f"Ek    = {res['Ek']:.6g} J" in lines and f"power = {res['power']:.6g} W" in lines
    head = lines.index("joint" + "".join(f"{h:>14s}" for h in (
        "F_x [N]", "F_y [N]", "F_z [N]", "M_x [N m]", "M_y [N m]", "M_z [N m]")))
    rows = lines[head + 1:]
    assert len(rows) == 3
    for j, (row, r) in enumerate(zip(rows, res["reactions"]), 1):
        cells = row.split()
        assert int(cells[0]) == j
        assert np.allclose([float(c) for c in cells[1:]], r["F"] + r["M"], rtol=1e-5, atol=1e-9)
