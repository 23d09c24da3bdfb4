"""anadyn sweep: a run on a local cluster (rows against the reference Newton–Euler), and bad
input as one line with exit status 2."""
import json
import shutil

import numpy as np
import pytest

import anadyn
from anadyn.cli import main
from anadyn.numeric import reference
from anadyn.verify.checks import rel_error

pq = pytest.importorskip("pyarrow.parquet")
pytest.importorskip("distributed")


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_sweep_on_a_local_cluster(tmp_path, capsys):
    out, cache = tmp_path / "out", tmp_path / "cache"
    rc = main(["sweep", "telegin-fig1", "--samples", "300", "--partition-rows", "120",
               "--workers", "1", "--range", "dq=-2:2", "--with", "fd", "--param", "mo1=30",
               "--seed", "4", "--out", out, "--cache-dir", cache, "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    r = json.loads(cap.out)
    assert (r["rows"], r["partitions"], r["workers"], r["workers_used"]) == (300, 3, 1, 1)
    assert r["kind"] == "states" and r["retried"] == 0 and r["rows_per_s"] > 0
    t = {k: np.array(v) for k, v in pq.read_table(out).to_pydict().items()}
    assert list(t)[-6:] == [f"fd{j}" for j in range(1, 7)] and len(t["q1"]) == 300
    q, dq, ddq, tau = (np.stack([t[f"{p}{j}"] for j in range(1, 7)], 1)
                       for p in ("q", "dq", "ddq", "tau"))
    assert np.abs(dq).max() <= 2
    nm = anadyn.load("telegin-fig1").numeric({"mo1": 30})
    assert rel_error(tau, [reference.rnea(nm, *s) for s in zip(q, dq, ddq)]) < 1e-9
    assert json.loads((out / "_sweep.json").read_text())["params"]["mo1"] == 30


@pytest.mark.parametrize("argv,msg", [
    (["nosuch", "--samples", "5"], "unknown robot 'nosuch'"),
    (["telegin-fig1", "--samples", "0"], "--samples must be at least 1"),
    (["telegin-fig1"], "--samples N is required"),
    (["telegin-fig1", "--samples", "5", "--range", "q=1"], "--range expects NAME=LO:HI"),
    (["telegin-fig1", "--samples", "5", "--range", "q9=0:1"], "joint 9 does not exist"),
    (["telegin-fig1", "--samples", "5", "--range", "q=2:1"], "LO ≤ HI"),
    (["telegin-fig1", "--samples", "5", "--with", "C"], "--with C: expected H or fd"),
    (["telegin-fig1", "--samples", "5", "--runs", "3"], "--runs: not an option of 'sweep'"),
    (["telegin-fig1", "--samples", "5", "--workers", "0"], "--workers must be at least 1"),
    (["telegin-fig1", "--samples", "5", "--param", "zz=1"], "no parameter 'zz'"),
    (["telegin-fig1", "--samples", "5", "--scheduler", "tcp://127.0.0.1:1",
      "--connect-timeout", "0.5"], "--scheduler tcp://127.0.0.1:1: cannot connect"),
    (["telegin-fig1", "--samples", "5", "--scheduler", "nohost"], "cannot connect"),
    (["control", "telegin-fig1", "--runs", "3"], "needs --runs N and --perturb P"),
    (["control", "telegin-fig1", "--runs", "3", "--perturb", "1"], "below 1"),
    (["control", "telegin-fig1", "--runs", "0", "--perturb", "0.1"], "--runs must be at least"),
    (["control", "telegin-fig1", "--runs", "2", "--perturb", "0.1", "--samples", "4"],
     "--samples: not an option of 'sweep control'"),
    (["control", "telegin-fig1", "--runs", "2", "--perturb", "0.1", "--integrator", "euler"],
     "--integrator expects"),
    (["telegin-fig1", "extra", "--samples", "5"], "unexpected argument 'extra'"),
])
def test_bad_input_is_one_line_exit_2(argv, msg, tmp_path, capsys):
    assert main(["sweep", *argv, "--out", tmp_path / "out"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("anadyn: error: ") and err.count("\n") == 1 and msg in err, err
    assert not (tmp_path / "out").exists()
