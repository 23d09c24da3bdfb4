"""`anadyn excite`: the CSV (header, rows, rest at t = 0, limits), the JSON, and bad options."""
import json

import numpy as np
import pytest

from tests.cli import run


def test_csv_and_json(tmp_path):
    out = tmp_path / "traj.csv"
    rc, so, err = run("excite", "telegin-fig2", "--harmonics", "2", "--period", "3",
                      "--samples", "20", "--restarts", "1", "--out", out, "--json")
    assert rc == 0, err
    res = json.loads(so)
    assert res["harmonics"] == 2 and res["period"] == 3 and res["limits_ok"] is True
    assert res["condition"] <= res["initial_condition"]
    a = np.array(res["coefficients"]["a"])
    b = np.array(res["coefficients"]["b"])
    assert np.abs(a.sum(axis=1)).max() < 1e-12                         # q̇(0) = 0
    assert np.abs((b * np.arange(1, 3)).sum(axis=1)).max() < 1e-12     # q̈(0) = 0
    lines = out.read_text().splitlines()
    N = a.shape[0]
    assert lines[0].split(",") == (["t"] + [f"q{j}" for j in range(1, N + 1)]
                                   + [f"dq{j}" for j in range(1, N + 1)]
                                   + [f"ddq{j}" for j in range(1, N + 1)])
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (20, 1 + 3 * N)
    assert np.allclose(data[:, 0], np.arange(20) * 3 / 20)
    assert np.abs(data[0, 1 + N:]).max() < 1e-12
    q, dq = data[:, 1:1 + N], data[:, 1 + N:1 + 2 * N]
    lim = res["limits"]
    assert np.all(q >= np.array(lim["q"])[:, 0]) and np.all(q <= np.array(lim["q"])[:, 1])
    assert np.all(np.abs(dq) <= np.array(lim["dq"]))


@pytest.mark.parametrize("extra", [["--harmonics", "1"], ["--period", "0"], ["--period", "-2"],
                                   ["--samples", "3"], ["--restarts", "0"],
                                   ["--harmonics", "x"]])
def test_bad_options_exit_2(tmp_path, extra):
    argv = ["excite", "telegin-fig2", "--harmonics", "2", "--period", "3",
            "--out", tmp_path / "t.csv", *extra]
    rc, _, err = run(*argv)
    assert rc == 2 and err.startswith("anadyn: error: ") and err.count("\n") == 1, err


def test_missing_out_folder_exit_2(tmp_path):
    rc, _, err = run("excite", "telegin-fig2", "--harmonics", "2", "--period", "3",
                     "--out", tmp_path / "nope" / "t.csv")
    assert rc == 2 and "does not exist" in err
