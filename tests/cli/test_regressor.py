"""`anadyn regressor`: the base parameters (JSON, text, LaTeX) and the base regressor as NumPy and
C code, checked end to end: Y_base(q, q̇, q̈) θ_base from the written files, θ_base from the
printed combinations, against the reference Newton–Euler."""
import ctypes
import importlib.util
import json
import subprocess

import numpy as np
import pytest
import symengine as se

from anadyn import load
from anadyn.codegen.c_backend import CFLAGS
from anadyn.numeric.reference import rnea
from tests.cli import run


def _theta(model, values=None):
    """The model's standard parameters by name (m1, mx1, …, ZZ6) at its parameter values."""
    nm = model.numeric(values)
    out = {}
    for j in range(model.N):
        I = nm.inertia[j]
        vals = (nm.mass[j], *nm.first_moment[j], I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2],
                I[2, 2])
        for c, v in zip(("m", "mx", "my", "mz", "XX", "XY", "XZ", "YY", "YZ", "ZZ"), vals):
            out[f"{c}{j + 1}"] = float(v)
    return nm, out


def _base_values(base, theta, params):
    sub = {se.Symbol(k): v for k, v in {**params, **theta}.items()}
    return np.array([float(se.sympify(b["combination"]).xreplace(sub)) for b in base])


def test_json_python_and_c_agree_with_the_reference(tmp_path):
    from anadyn.model.io.export import model_to_yaml

    py, cdir = tmp_path / "reg.py", tmp_path / "c"
    rigid = tmp_path / "puma560.yaml"              # the rigid arm (the published drives removed)
    rigid.write_text(model_to_yaml(load("puma560").without_drives()))
    rc, out, err = run("regressor", rigid, "--json", "--python", py, "--c", cdir)
    assert rc == 0, err
    res = json.loads(out)
    assert res["rank"] == len(res["base"]) == 36 and len(res["standard"]) == 60
    assert res["standard"][:3] == ["m1", "mx1", "my1"]
    assert set(res["ops"]) >= {"mul", "add", "div", "trig", "call"} and res["ops"]["mul"] > 0
    model = load("puma560").without_drives()
    nm, theta = _theta(model)
    tb = _base_values(res["base"], theta, {})
    spec = importlib.util.spec_from_file_location("reg_puma", py)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    c = cdir / "anadyn_puma560_regressor.c"
    lib = tmp_path / "reg.so"
    subprocess.run(["cc", *CFLAGS, "-shared", "-fPIC", str(c), "-o", str(lib), "-lm"],
                   check=True)
    f = ctypes.CDLL(str(lib)).puma560_regressor
    f.restype = None
    rng = np.random.default_rng(4)
    for _ in range(4):
        q, dq, ddq = rng.uniform(-3, 3, 6), rng.normal(size=6), rng.normal(size=6)
        tau = rnea(nm, q, dq, ddq)
        Y = mod.regressor(q, dq, ddq)
        assert Y.shape == (6, 36)
        assert np.abs(Y @ tb - tau).max() <= 1e-9 * max(1.0, np.abs(tau).max())
        Yc = np.zeros(6 * 36)
        bufs = [np.ascontiguousarray(x) for x in (q, dq, ddq)] + [Yc]
        f(*[b.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for b in bufs])
        assert np.abs(Yc.reshape(6, 36) - Y).max() <= 1e-12 * max(1.0, np.abs(Y).max())


def test_symbolic_robot_text_latex_and_params(tmp_path):
    """Telegin Fig. 3 (symbolic parameters, --param g=9.5): the text lists its 19 base
    parameters, all exact, and the LaTeX document one line each."""
    tex = tmp_path / "b.tex"
    rc, out, err = run("regressor", "telegin-fig3", "--latex", tex, "--param", "g=9.5")
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("telegin-fig3: 40 standard parameters") and "rank 19" in lines[0]
    assert sum(1 for x in lines if x.startswith("  ")) == 19
    assert "numeric" not in out
    t = tex.read_text()
    assert t.startswith(r"\documentclass") and t.count("&=") == 19


def test_python_module_of_a_symbolic_robot_reads_p(tmp_path):
    """Telegin Fig. 1 keeps its symbols: the NumPy regressor takes p[], and at values other than
    the defaults it still gives τ with the combinations evaluated there."""
    py = tmp_path / "reg.py"
    rc, out, err = run("regressor", "telegin-fig1", "--json", "--python", py)
    assert rc == 0, err
    res = json.loads(out)
    model = load("telegin-fig1")
    vals = {k: v * 1.2 for k, v in model.parameter_values().items()}
    nm, theta = _theta(model, vals)
    tb = _base_values(res["base"], theta, vals)
    spec = importlib.util.spec_from_file_location("reg_fig1", py)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    p = np.array([vals[n] for n in mod.PARAMS])
    rng = np.random.default_rng(5)
    q, dq, ddq = rng.uniform(-3, 3, 6), rng.normal(size=6), rng.normal(size=6)
    tau = rnea(nm, q, dq, ddq)
    assert np.abs(mod.regressor(q, dq, ddq, p) @ tb - tau).max() <= 1e-9 * max(1, abs(tau).max())


@pytest.mark.parametrize("argv", [["regressor", "nosuch-robot"],
                                  ["regressor", "rx90", "--param", "nosuch=1"],
                                  ["regressor", "telegin-fig1", "--param", "g=x"]])
def test_bad_input_is_one_line_exit_2(argv):
    rc, out, err = run(*argv)
    assert rc == 2 and err.startswith("anadyn: error: ") and err.count("\n") == 1, err


DRIVEN = """name: driven
gravity: {axis: -y, value: 9.81}
bodies:
  - joint: {type: revolute, axis: z, armature: 0.3, friction: {viscous: 0.5, coulomb: 0.2}}
    mass: 1.5
    com: [0.1, 0.02, 0.05]
    inertia: {xx: 0.02, yy: 0.03, zz: 0.04, at: com}
  - joint: {type: revolute, axis: y, friction: {coulomb: [0.4, 0.1]}}
    offset: [0.3, 0, 0]
    mass: 1.0
    com: [0.2, 0, 0.01]
    inertia: {xx: 0.01, yy: 0.02, zz: 0.02, xy: 0.001, at: com}
  - joint: {type: prismatic, axis: x, armature: 0.05, friction: {viscous: 1.2}}
    offset: [0.25, 0, 0.1]
    mass: 0.5
    com: [0.05, 0.01, 0]
    inertia: {xx: 0.001, yy: 0.002, zz: 0.002, at: com}
"""


def test_drive_parameters_in_json_python_and_c(tmp_path):
    """A YAML robot with armature, viscous, symmetric and asymmetric Coulomb friction: the JSON
    lists the drive parameters; the NumPy and C base regressors (sign q̇ printed by each, joints
    at rest included) times θ_base is the reference τ + F(q̇)."""
    from anadyn.numeric.reference import friction_forces

    y = tmp_path / "driven.yaml"
    y.write_text(DRIVEN)
    py, cdir = tmp_path / "reg.py", tmp_path / "c"
    rc, out, err = run("regressor", y, "--json", "--python", py, "--c", cdir)
    assert rc == 0, err
    res = json.loads(out)
    assert res["drives"] == ["Ia1", "Fv1", "Fc1", "Fcp2", "Fcm2", "Ia3", "Fv3"]
    assert res["standard"][30:] == res["drives"]
    model = load(str(y))
    nm, theta = _theta(model)
    theta.update(Ia1=0.3, Fv1=0.5, Fc1=0.2, Fcp2=0.4, Fcm2=0.1, Ia3=0.05, Fv3=1.2)
    tb = _base_values(res["base"], theta, {})
    spec = importlib.util.spec_from_file_location("reg_driven", py)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    lib = tmp_path / "reg.so"
    subprocess.run(["cc", *CFLAGS, "-shared", "-fPIC", str(cdir / "anadyn_driven_regressor.c"),
                    "-o", str(lib), "-lm"], check=True)
    f = ctypes.CDLL(str(lib)).driven_regressor
    f.restype = None
    r = res["rank"]
    rng = np.random.default_rng(6)
    for k in range(6):
        q, dq, ddq = rng.uniform(-3, 3, 3), rng.normal(size=3), rng.normal(size=3)
        dq[k % 3] = 0.0 if k < 3 else dq[k % 3]
        tau = rnea(nm, q, dq, ddq) + friction_forces(nm, dq)
        Y = mod.regressor(q, dq, ddq)
        assert np.abs(Y @ tb - tau).max() <= 1e-9 * max(1.0, np.abs(tau).max())
        Yc = np.zeros(3 * r)
        bufs = [np.ascontiguousarray(x) for x in (q, dq, ddq)] + [Yc]
        f(*[b.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for b in bufs])
        assert np.abs(Yc.reshape(3, r) - Y).max() <= 1e-12 * max(1.0, np.abs(Y).max())
