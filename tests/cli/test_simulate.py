"""`anadyn simulate`: the CSV contract, the plots, and one-line errors (exit 2) for bad input."""
import subprocess
import sys

import numpy as np
import pytest

from anadyn import load
from anadyn.cli import main
from anadyn.numeric import reference as ref


def run(*args):
    p = subprocess.run([sys.executable, "-m", "anadyn.cli", *map(str, args)], capture_output=True,
                       text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def test_free_motion_csv_and_plots(tmp_path):
    out = tmp_path / "free"
    rc, stdout, err = run("simulate", "telegin-fig3", "--integrator", "taylor", "--order", "16",
                          "--duration", "0.5", "--q0", "0.1,0.2,0.3,0.1", "--dq0", "1,0,-1,0.2",
                          "--param", "mo4=3.5", "--samples", "26", "--out", out)
    assert rc == 0, err
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert lines[0] == "t,q1,q2,q3,q4,dq1,dq2,dq3,dq4,E"
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert data.shape == (26, 10)
    assert np.allclose(data[0, :9], [0, 0.1, 0.2, 0.3, 0.1, 1, 0, -1, 0.2])
    # E = E_k + E_p by the independent reference, conserved
    nm = load("telegin-fig3").numeric({"mo4": 3.5})
    q, dq = data[0, 1:5], data[0, 5:9]
    E0 = ref.kinetic_energy(nm, q, dq) + ref.potential_energy(nm, q)
    assert data[0, 9] == pytest.approx(E0, rel=1e-12)
    assert np.abs(data[:, 9] - E0).max() < 1e-8 * abs(E0)
    for name in ("joints", "energy", "power"):
        png = out / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "taylor order 16" in stdout


def test_controlled_run_in_process(tmp_path, capsys):
    out = tmp_path / "ctrl"
    rc = main(["simulate", "telegin-fig1", "--integrator", "dop853", "--duration", "0.4",
               "--control", "timofeev", "--omega", "12", "--x0", "0.01,0,0,0,0.02,0",
               "--no-gyro", "--samples", "21", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert header == ",".join(["t"] + [f"q{i}" for i in range(1, 7)]
                              + [f"dq{i}" for i in range(1, 7)] + ["E"])
    ctrl = (out / "control.csv").read_text().splitlines()
    assert ctrl[0].startswith("t,qp1,") and ctrl[0].endswith(",power") and len(ctrl) == 22
    for name in ("joints", "errors", "energy", "power"):
        assert (out / f"{name}.png").stat().st_size > 1000


@pytest.mark.parametrize("args,needle", [
    (["--integrator", "euler"], "--integrator"),
    (["--duration", "-1"], "--duration"),
    (["--q0", "1,2"], "--q0 expects 4"),
    (["--param", "nosuch=1"], "no parameter 'nosuch'"),
    (["--param", "mo4=-2"], "mass must be positive"),
    (["--order", "1"], "--order"),
    (["--x0", "0.1,0,0,0"], "only with --control"),
    (["--control", "pid"], "--control"),
    (["--control", "timofeev", "--trajectory", "zigzag"], "--trajectory"),
    (["--control", "timofeev", "--gain-a", "1,2"], "--gain-a"),
    (["--control", "timofeev", "--omega", "0"], "--omega"),
    (["--control", "timofeev", "--model-param", "foo=1"], "no parameter 'foo'"),
    (["--integrator", "rk45", "--step", "0.1"], "--step"),
    (["--bogus"], "no such option"),
])
def test_bad_input_exits_2(tmp_path, capsys, args, needle):
    base = ["simulate", "telegin-fig3", "--out", str(tmp_path / "x")]
    if "--duration" not in args:
        base += ["--duration", "0.2"]
    rc = main(base + args)
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("anadyn: error:") and len(err.strip().splitlines()) == 1
    assert needle.lower() in err.lower()


def test_missing_required_options_exit_2(tmp_path, capsys):
    assert main(["simulate", "telegin-fig3", "--out", str(tmp_path)]) == 2
    assert "--duration" in capsys.readouterr().err
    assert main(["simulate", "telegin-fig3", "--duration", "1"]) == 2
    assert "--out" in capsys.readouterr().err
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["simulate", "telegin-fig3", "--duration", "1", "--out", str(f)]) == 2
    assert main(["simulate", "nosuch-robot", "--duration", "1", "--out", str(tmp_path)]) == 2
