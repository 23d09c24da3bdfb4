"""Sweeps on Dask (anadyn.numeric.sweep): the partitions against the reference Newton–Euler, the
perturbed plants, and a local cluster of two worker processes — one of them killed mid-sweep
without a row lost or written twice."""
import dataclasses
import io
import json
import os
import shutil
import signal

import numpy as np
import pytest

import anadyn
from anadyn.numeric import reference
from anadyn.numeric import sweep as sw
from anadyn.store import model_key
from anadyn.verify.checks import rel_error
from anadyn.verify.random_robots import random_model

pq = pytest.importorskip("pyarrow.parquet")
pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
TOL = 1e-9


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("sweep-cache"))


def table(data: bytes) -> dict:
    return {k: np.array(v) for k, v in pq.read_table(io.BytesIO(data)).to_pydict().items()}


def block(t: dict, prefix: str, N: int) -> np.ndarray:
    return np.stack([t[f"{prefix}{j}"] for j in range(1, N + 1)], axis=1)


def args(model, cache, index=0, seed=3, n=50, box=None, outputs=("H", "fd")):
    vals = model.parameter_values()
    return (model_key(model), sw.model_bytes(model), tuple(sorted(vals.items())), index, seed,
            n, box or sw.state_box(model), outputs, cache)


def test_model_travels_as_bytes():
    m = anadyn.load("telegin-fig1")
    back = sw.model_from_bytes(sw.model_bytes(m))
    assert back == m and model_key(back) == model_key(m)


@pytest.mark.parametrize("seed", [0, 1])
def test_state_partition_against_reference(seed, cache):
    """τ, H and fd of a partition of a random robot against the reference Newton–Euler."""
    model = random_model(np.random.default_rng(100 + seed), 3)
    box = sw.state_box(model, ["dq=-3:3", "ddq2=-7:-6"])
    r = sw.state_partition(*args(model, cache, index=2, box=box))
    assert r["rows"] == 50 and r["index"] == 2 and r["worker"] == "local"
    t = table(r["parquet"])
    N = model.N
    assert list(t) == sw.columns(N, ("H", "fd"))
    q, dq, ddq, tau = (block(t, p, N) for p in ("q", "dq", "ddq", "tau"))
    lo, hi = np.array(box["q"]).T
    assert (q >= lo).all() and (q <= hi).all() and q.std(axis=0).min() > 0.1 * (hi - lo).min()
    assert (np.abs(dq) <= 3).all() and (ddq[:, 1] >= -7).all() and (ddq[:, 1] <= -6).all()
    nm = model.numeric()
    assert rel_error(tau, [reference.rnea(nm, *s) for s in zip(q, dq, ddq)]) < TOL
    H = np.stack([t[f"H{i}_{j}"] for i in range(1, N + 1) for j in range(1, N + 1)], axis=1)
    assert rel_error(H.reshape(-1, N, N), [reference.mass_matrix(nm, x) for x in q]) < TOL
    assert rel_error(block(t, "fd", N), ddq, floor=1.0) < 1e-8


def test_partition_is_pure(cache):
    """The same arguments give the same bytes; another index (or seed) other rows."""
    model = anadyn.load("telegin-fig1")
    a = sw.state_partition(*args(model, cache, index=1))["parquet"]
    assert sw.state_partition(*args(model, cache, index=1))["parquet"] == a
    for other in (args(model, cache, index=2), args(model, cache, index=1, seed=4)):
        assert not np.allclose(table(sw.state_partition(*other)["parquet"])["q1"], table(a)["q1"])


def test_state_box_defaults_and_ranges():
    panda = anadyn.load("panda")
    box = sw.state_box(panda)
    for b, (lo, hi), (dlo, dhi) in zip(panda.bodies, box["q"], box["dq"]):
        assert (lo, hi) == b.joint.limits[:2] and dhi == -dlo == b.joint.limits[2]
    assert box["ddq"] == [[-5.0, 5.0]] * 7
    fig1 = anadyn.load("telegin-fig1")            # a prismatic joint first, no limits given
    box = sw.state_box(fig1, ["q=-1:2", "q3=0:0.5", "ddq=-1:1"])
    assert box["q"][0] == [-1.0, 2.0] and box["q"][2] == [0.0, 0.5]
    assert box["ddq"] == [[-1.0, 1.0]] * 6 and box["dq"][0] == [-1.0, 1.0]
    assert sw.state_box(fig1)["q"][0] == [-1.0, 1.0] and sw.state_box(fig1)["q"][2][1] == np.pi
    for bad, msg in (("q=1", "NAME=LO:HI"), ("q=a:b", "two numbers"), ("x=0:1", "q, dq or ddq"),
                     ("q7=0:1", "joint 7 does not exist"), ("q=2:1", "LO ≤ HI"),
                     ("dq=0:inf", "finite")):
        with pytest.raises(anadyn.InputError, match=msg):
            sw.state_box(fig1, [bad])


def test_scaled_plant_against_reference(cache):
    """The scaled model at κ = k equals the reference Newton–Euler of the model whose bodies
    have k_j times their mass, first moment and inertia."""
    model = random_model(np.random.default_rng(7), 3)
    plant = sw.scaled(model)
    k = [0.7, 1.3, 1.1]
    c = anadyn.compile(plant, {f"kappa{j}": x for j, x in enumerate(k, 1)}, cache=cache)
    heavier = dataclasses.replace(model, bodies=tuple(
        dataclasses.replace(b, mass=x * b.mass, first_moment=tuple(x * f for f in b.first_moment),
                            inertia=tuple(tuple(x * e for e in row) for row in b.inertia))
        for b, x in zip(model.bodies, k)))
    nm = heavier.numeric()
    rng = np.random.default_rng(1)
    q, dq, ddq = rng.uniform(-2, 2, (3, 20, 3))
    assert rel_error(c.tau(q, dq, ddq), [reference.rnea(nm, *s) for s in zip(q, dq, ddq)]) < TOL
    with pytest.raises(anadyn.InputError, match="kappa1"):
        sw.scaled(sw.scaled(model))


def control_args(model, index, first, n, perturb, cache, seed=5):
    plant = sw.scaled(model)
    vals = model.parameter_values()
    settings = {"q0": [0.0] * model.N, "amplitude": [0.1] * model.N, "period": 2.0,
                "omega": 10.0, "zeta": 1.0, "duration": 1.0, "samples": 51,
                "integrator": "dop853", "rtol": 1e-10, "atol": 1e-10}
    return (model_key(plant), sw.model_bytes(plant), tuple(sorted(vals.items())), index, first,
            n, seed, perturb, settings, cache)


def test_control_partition(cache):
    """Unperturbed, the closed loop tracks exactly (ẍ + Aẋ + Bx = 0 from x = 0); perturbed, it
    does not; a run's row does not depend on the partition it is in."""
    model = anadyn.load("telegin-fig1")
    exact = table(sw.control_partition(*control_args(model, 0, 0, 1, 0.0, cache))["parquet"])
    assert list(exact) == sw.control_columns(6)
    assert exact["ok"][0] and exact["e_max"][0] < 1e-7 and exact["k_dev"][0] == 0
    four = table(sw.control_partition(*control_args(model, 0, 0, 4, 0.3, cache))["parquet"])
    two = table(sw.control_partition(*control_args(model, 1, 2, 2, 0.3, cache))["parquet"])
    assert list(four["run"]) == [0, 1, 2, 3] and list(two["run"]) == [2, 3]
    for c in sw.control_columns(6):
        assert list(four[c][2:]) == list(two[c]), c
    assert four["ok"].all() and (four["e_max"] > 1e-4).all()
    assert (four["e_rms"] <= four["e_max"]).all() and (four["e_final"] <= four["e_max"]).all()
    k = block(four, "k", 6)
    assert np.allclose(k, [sw.factors(5, r, 6, 0.3) for r in range(4)])
    assert ((k > 0.7) & (k < 1.3)).all() and np.allclose(four["k_dev"], np.abs(k - 1).max(1))
    wild = list(control_args(model, 0, 0, 1, 0.3, cache))
    wild[8] = dict(wild[8], amplitude=[1e200] * 6)          # a motion that overflows
    bad = table(sw.control_partition(*wild)["parquet"])
    assert not bad["ok"][0] and np.isnan(bad["e_max"][0]) and bad["error"][0]
    assert bad["k1"][0] == four["k1"][0]


# -- on a local cluster of two worker processes ---------------------------------------------
@pytest.fixture(scope="module")
def client(cache):
    distributed = pytest.importorskip("distributed")
    import logging

    anadyn.compile("telegin-fig1", cache=cache)          # the workers only load it
    local = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                     dashboard_address=None, silence_logs=logging.ERROR)
    c = distributed.Client(local, set_as_default=False)
    try:
        yield c
    finally:
        c.close()
        local.close()


def files(folder) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_sweep_writes_the_partitions(client, cache, tmp_path):
    """The files are the partitions computed here, byte for byte; a run again writes the same
    bytes, and drops the partitions of an earlier, larger sweep."""
    model = anadyn.load("telegin-fig1")
    (tmp_path / "part-00009.parquet").write_bytes(b"stale")
    res = sw.sweep(model, 1100, tmp_path, seed=3, partition_rows=250, client=client,
                   cache=cache, timeout=120)
    assert (res.rows, res.partitions, res.workers, res.retried) == (1100, 5, 2, 0)
    got = files(tmp_path)
    assert sorted(got) == ["_sweep.json"] + [f"part-{i:05d}.parquet" for i in range(5)]
    box = sw.state_box(model)
    for i, n in enumerate([250] * 4 + [100]):
        here = sw.state_partition(*args(model, cache, index=i, n=n, box=box, outputs=()))
        assert got[f"part-{i:05d}.parquet"] == here["parquet"]
    man = json.loads(got["_sweep.json"])
    assert man["robot"] == "telegin-fig1" and man["samples"] == 1100 and man["seed"] == 3
    assert man["columns"] == sw.columns(6) and len(man["partitions"]) == 5
    assert pq.read_table(tmp_path).num_rows == 1100
    sw.sweep(model, 1100, tmp_path, seed=3, partition_rows=250, client=client, cache=cache,
             timeout=120)
    assert files(tmp_path) == got


def test_sweep_by_scheduler_address_and_control(client, cache, tmp_path):
    """``scheduler=ADDRESS`` uses the running cluster; closed loops on it give the rows of
    the partitions computed here."""
    model = anadyn.load("telegin-fig1")
    address = client.scheduler_info()["address"]
    res = sw.sweep(model, 10, tmp_path / "s", scheduler=address, cache=cache, timeout=60)
    assert res.rows == 10 and res.workers == 2
    res = sw.sweep_control(model, 3, 0.3, tmp_path / "c", seed=5, duration=1.0,
                           amplitude=[0.1] * 6, samples=51, rtol=1e-10, atol=1e-10,
                           partition_rows=2, client=client, cache=cache, timeout=120)
    assert (res.rows, res.partitions) == (3, 2)
    for i, (first, n) in enumerate([(0, 2), (2, 1)]):
        here = sw.control_partition(*control_args(model, i, first, n, 0.3, cache))
        assert (tmp_path / "c" / f"part-{i:05d}.parquet").read_bytes() == here["parquet"]
    man = json.loads((tmp_path / "c" / "_sweep.json").read_text())
    assert man["kind"] == "control" and man["runs"] == 3 and man["perturb"] == 0.3


def test_a_lost_worker_loses_and_duplicates_no_row(client, cache, tmp_path):
    """A worker killed while it runs partitions: they run again elsewhere (retried), and the
    folder is the one of a sweep without failure, byte for byte."""
    model = anadyn.load("telegin-fig1")
    kw = dict(seed=11, partition_rows=20000, outputs=("H",), client=client, cache=cache,
              timeout=180)
    sw.sweep(model, 240000, tmp_path / "ok", **kw)
    pids = client.run(os.getpid)
    killed = []

    def kill(done, total):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys and w in pids]
        assert busy and done < total, "nothing was running to kill"
        os.kill(pids[busy[0]], signal.SIGKILL)
        killed.append(busy[0])

    res = sw.sweep(model, 240000, tmp_path / "lost", progress=kill, **kw)
    assert killed and res.retried >= 1
    assert res.rows == 240000 and res.partitions == 12
    assert files(tmp_path / "lost") == files(tmp_path / "ok")
    q = pq.read_table(tmp_path / "lost", columns=["q1", "q2"])
    pairs = np.stack([np.array(q["q1"]), np.array(q["q2"])], axis=1)
    assert len(np.unique(pairs, axis=0)) == 240000
