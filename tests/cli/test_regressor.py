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
    py, cdir = tmp_path / "reg.py", tmp_path / "c"
    rc, out, err = run("regressor", "puma560", "--json", "--python", py, "--c", cdir)
    assert rc == 0, err
    res = json.loads(out)
    assert res["rank"] == len(res["base"]) == 36 and len(res["standard"]) == 60
    assert res["standard"][:3] == ["m1", "mx1", "my1"]
    assert set(res["ops"]) >= {"mul", "add", "div", "trig", "call"} and res["ops"]["mul"] > 0
    model = load("puma560").without_drives()       # Y has no armature/friction columns yet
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
