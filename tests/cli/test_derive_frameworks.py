"""`anadyn derive --casadi FILE --jax FILE`: deterministic, standalone modules (each imports only
its framework; the JAX one switches a fresh interpreter to 64-bit)."""
import subprocess
import sys

import pytest

from tests.cli import run

pytest.importorskip("casadi")
pytest.importorskip("jax")

LOAD = ("import sys; sys.modules.pop('anadyn', None); "
        "sys.path = [p for p in sys.path if 'anadyn' not in p and p not in ('', '.')]; "
        "import importlib.util as u; "
        "s = u.spec_from_file_location('m', r'{path}'); m = u.module_from_spec(s); "
        "s.loader.exec_module(m); assert 'anadyn' not in sys.modules; ")


def _run(code, cwd):
    p = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True,
                       cwd=cwd, timeout=300)
    assert p.returncode == 0, p.stderr
    return p.stdout.strip()


def test_casadi_and_jax_modules_are_standalone_and_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    for d in (a, b):
        rc, _, err = run("derive", "telegin-fig3", "--casadi", d / "fig3_casadi.py",
                         "--jax", d / "fig3_jax.py", "--no-cache")
        assert rc == 0, err
    for f in ("fig3_casadi.py", "fig3_jax.py"):
        assert (a / f).read_bytes() == (b / f).read_bytes()
    out = _run(LOAD.format(path=a / "fig3_casadi.py")
               + "print(m.tau.name_in(), m.H([0.1] * 4, m.P_DEFAULT).shape)",
               tmp_path)
    assert out == "['q', 'dq', 'ddq', 'p'] (4, 4)"
    out = _run(LOAD.format(path=a / "fig3_jax.py")
               + "import jax.numpy as jnp; print(jnp.zeros(1).dtype, m.H([0.1] * 4).shape)",
               tmp_path)
    assert out == "float64 (4, 4)"


def test_a_missing_folder_is_an_input_error(tmp_path):
    rc, _, err = run("derive", "telegin-fig3", "--jax", tmp_path / "no" / "x.py")
    assert rc == 2 and "--jax" in err and "does not exist" in err
