"""`anadyn simulate`: the CSV contract, the plots, and one-line errors (exit 2) for bad input."""
import json
import shutil

import numpy as np
import pytest

from anadyn import load
from anadyn.cli import main
from anadyn.numeric import reference as ref
from tests.cli import run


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
    (["--backend", "gpu"], "--backend"),
    (["--integrator", "dop853", "--backend", "c"], "for --integrator taylor only"),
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


def test_json_summary(tmp_path, capsys):
    out = tmp_path / "j"
    assert main(["simulate", "telegin-fig3", "--duration", "0.3", "--samples", "7",
                 "--q0", "0.1,0.2,0.3,0.1", "--no-plots", "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert res["robot"] == "telegin-fig3" and res["integrator"] == "taylor"
    assert res["order"] == 20 and res["samples"] == 7 and res["duration"] == 0.3
    assert res["q"] == pytest.approx(data[-1, 1:5], rel=1e-15)
    assert res["dq"] == pytest.approx(data[-1, 5:9], rel=1e-15)
    assert 0 <= res["energy_drift"] < 1e-8 and res["x"] is None
    # the compiled tape when there is a compiler; the integration's time apart from the set-up
    assert res["backend"] == ("c" if shutil.which("cc") else "numpy")
    assert res["steps"] > 0 and 0 < res["wall_s"] and res["setup_s"] >= 0
    assert res["files"] == [str(out / "trajectory.csv")]


@pytest.mark.parametrize("args,needle", [
    (["--param", "mo4=1e308"], "ddq at t = 0"),
    (["--dq0", "1e200,1e200,1e200,1e200", "--integrator", "dop853"], "E_k at t = 0"),
])
def test_overflow_is_one_line_exit_2(tmp_path, capsys, args, needle):
    """Inputs too large for double precision: one line naming what is not finite, exit 2,
    nothing written, no NumPy RuntimeWarning (and no endless integration)."""
    out = tmp_path / "x"
    rc = main(["simulate", "telegin-fig3", "--duration", "0.2", "--out", str(out)] + args)
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1, err
    assert err.startswith("anadyn: error: not finite") and needle in err
    assert "RuntimeWarning" not in err and not out.exists()
