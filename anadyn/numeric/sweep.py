"""Sweeps on Dask: many states of one robot, or many perturbed closed loops, as Parquet.

**States** (:func:`sweep`).  ``samples`` states are drawn uniformly in the box

    q_j ∈ [q_lo,j, q_hi,j],   q̇_j ∈ [q̇_lo,j, q̇_hi,j],   q̈_j ∈ [q̈_lo,j, q̈_hi,j]

(by default the joint limits ``Joint.limits`` — q within [q_lo, q_hi], |q̇| ≤ q̇_max — and where
a joint has none, ±π rad for revolute and helical joints, ±1 m for prismatic ones, |q̇| ≤ 2 rad/s,
1 m/s (:func:`anadyn.numeric.excite.joint_limits`), and |q̈| ≤ :data:`DEFAULT_DDQ`), and each
row gets the generalized forces of form 1 from the compiled C (:func:`anadyn.compile`)

    τ = H(q) q̈ + h(q, q̇) + G(q)

(with drives: the armature in H and the friction F(q̇) added), optionally the inertia matrix
``H`` (columns ``H1_1 … HN_N``, row-major) and the forward dynamics of the row's own τ,
``fd`` = H⁻¹(τ − h − G − F) (columns ``fd1 … fdN``; the unrolled LDLᵀ of the generated code,
equal to q̈ up to rounding, so ``fd − ddq`` measures how well H is conditioned).

**Closed loops** (:func:`sweep_control`).  Run r simulates Timofeev's law
(:mod:`anadyn.numeric.control`) tracking q_p(t) = q0 + a sin(2π t / T_p) from q(0) = q_p(0),
q̇(0) = q̇_p(0), for ``duration`` seconds, on a plant whose bodies are heavier or lighter than
the controller believes: body j's mass, first moment and inertia tensor are multiplied by

    k_j = 1 + P u_j,   u_j uniform on [−1, 1]   (0 ≤ P < 1; the controller uses k_j = 1)

— a change of density, so a realisable body stays realisable.  The row of run r holds r, the
seed, k_1..k_N, ``k_dev`` = max_j |k_j − 1|, and the tracking error x = q − q_p over
``samples`` equally spaced times: ``e_max`` = max |x_j(t)|, ``e_rms`` = RMS of x_j(t) over
joints and times, ``e_final`` = max_j |x_j(T)|; ``ok`` is False (and ``error`` says why, the
numbers NaN) for a run whose motion blew up.  The scaled plant is one model with symbols
``kappa1..kappaN`` (:func:`scaled`), derived once, so a run only changes parameter values.

**Determinism.**  Partition i of a sweep with seed s draws from ``np.random.default_rng([s,
i])`` (states), run r from ``np.random.default_rng([s, r])`` (closed loops): a partition is a
pure function of its arguments, computed again after a lost worker with the same rows, and
written by the driver, once, as ``DIR/part-{i:05d}.parquet`` through a temporary file
(:mod:`anadyn.files`).  A sweep run again writes the same bytes; the states depend on the
partition size (``partition_rows``), the runs do not.  ``DIR/_sweep.json`` (written last) names
the robot, the kind, seed, sizes, columns, ranges and partitions.

**Workers** receive the model itself (:func:`anadyn.store.encode`, a few kB; never a path),
and each worker process loads its compiled library (states) or sealed derivation (closed loops)
once from its store — building it there the first time — and keeps it for the tasks that
follow.  Without a scheduler, :func:`cluster` starts a local cluster of processes (one thread
each; the driver compiles first, so the workers only load).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator, Mapping, Sequence

import numpy as np

from anadyn.errors import InputError
from anadyn.store import model_bytes, model_from_bytes

FORMAT = 1
#: |q̈| bound of a joint with no range given (rad/s², m/s²)
DEFAULT_DDQ = {"revolute": 5.0, "helical": 5.0, "prismatic": 2.0}
#: rows per partition: states, closed-loop runs
PARTITION_ROWS = 100_000
CONTROL_ROWS = 10
OUTPUTS = ("H", "fd")
KINDS = ("q", "dq", "ddq")
#: seconds to wait for a scheduler to answer
CONNECT_TIMEOUT = 10.0

__all__ = ["sweep", "sweep_control", "cluster", "state_box", "scaled", "columns",
           "control_columns", "state_partition", "control_partition", "SweepResult",
           "DEFAULT_DDQ"]


# ----------------------------------------------------------------------------------------------
# the model on the wire, and what each worker keeps
# ----------------------------------------------------------------------------------------------
# model_bytes, model_from_bytes (imported above): the store's codec of a model, expressions as a
# node table


#: per worker process: (what, model key, values, cache) → a Compiled or a Dynamics
_LOADED: dict = {}


def _compiled(key: str, data: bytes, values: tuple, cache):
    """This process's :func:`anadyn.compile` of the model (loaded once per process)."""
    k = ("compiled", key, values, cache)
    c = _LOADED.get(k)
    if c is None:
        from anadyn.numeric.compiled import compile

        c = _LOADED[k] = compile(model_from_bytes(data), dict(values), cache=cache)
    return c


def _derived(key: str, data: bytes, cache):
    """This process's sealed derivation of the model (from the store, once per process)."""
    k = ("derived", key, cache)
    d = _LOADED.get(k)
    if d is None:
        from anadyn.derivation import derive

        d = _LOADED[k] = derive(model_from_bytes(data), cache=cache)
    return d


def load_on_worker(what: str, key: str, data: bytes, values: tuple, cache) -> str:
    """Load (or build, the first time) the compiled library (``what="compiled"``) or the sealed
    derivation (``"derived"``) in this worker process; its address."""
    if what == "compiled":
        _compiled(key, data, values, cache)
    else:
        _derived(key, data, cache)
    return _worker_address()


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def _parquet(names: Sequence[str], cols: Sequence) -> bytes:
    """A Parquet file of the columns, as bytes (the same bytes for the same columns; no
    dictionary encoding: random doubles have no repeats, and trying costs five times the
    writing)."""
    import io

    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_arrays([pa.array(c) for c in cols], names=list(names))
    buf = io.BytesIO()
    pq.write_table(table, buf, use_dictionary=False)
    return buf.getvalue()


# ----------------------------------------------------------------------------------------------
# states
# ----------------------------------------------------------------------------------------------
def columns(N: int, outputs: Sequence[str] = ()) -> list[str]:
    """``q1..qN, dq1..dqN, ddq1..ddqN, tau1..tauN``, then ``H1_1..HN_N`` and ``fd1..fdN``."""
    cols = [f"{p}{j}" for p in ("q", "dq", "ddq", "tau") for j in range(1, N + 1)]
    if "H" in outputs:
        cols += [f"H{i}_{j}" for i in range(1, N + 1) for j in range(1, N + 1)]
    if "fd" in outputs:
        cols += [f"fd{j}" for j in range(1, N + 1)]
    return cols


def state_box(model, given=None) -> dict[str, list[list[float]]]:
    """The box the states are drawn from: ``{"q": [[lo, hi], …N], "dq": …, "ddq": …}``.

    ``given``: items ``NAME=LO:HI`` (text, as ``--range``) or a mapping NAME → (lo, hi), NAME
    one of q, dq, ddq (every joint) or q3, dq3, ddq3 (joint 3); later items win.  The defaults:
    the module docstring.
    """
    from anadyn.numeric.excite import joint_limits

    N = model.N
    lo, hi, vmax = joint_limits(model)
    amax = [DEFAULT_DDQ[b.joint.type.name] for b in model.bodies]
    box = {"q": [[float(a), float(b)] for a, b in zip(lo, hi)],
           "dq": [[-float(v), float(v)] for v in vmax],
           "ddq": [[-a, a] for a in amax]}
    items = given.items() if isinstance(given, Mapping) else \
        [_range_item(t) for t in (given or [])]
    for name, (a, b) in items:
        kind = name.rstrip("0123456789")
        if kind not in KINDS:
            raise InputError(f"--range {name}: expected q, dq or ddq, optionally with a joint "
                             f"number (q3=-1:1)")
        a, b = float(a), float(b)
        if not (math.isfinite(a) and math.isfinite(b) and a <= b):
            raise InputError(f"--range {name}={a:g}:{b:g}: expected finite LO ≤ HI")
        digits = name[len(kind):]
        if digits:
            j = int(digits)
            if not 1 <= j <= N:
                raise InputError(f"--range {name}: joint {j} does not exist ({model.name} has "
                                 f"joints 1..{N})")
            box[kind][j - 1] = [a, b]
        else:
            box[kind] = [[a, b] for _ in range(N)]
    return box


def _range_item(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LO:HI`` → (NAME, (LO, HI))."""
    name, eq, rest = str(text).partition("=")
    lo, colon, hi = rest.partition(":")
    if not (eq and colon and name.strip()):
        raise InputError(f"--range expects NAME=LO:HI (e.g. q=-3.14:3.14 or dq2=-1:1), "
                         f"got '{text}'")
    try:
        return name.strip(), (float(lo), float(hi))
    except ValueError:
        raise InputError(f"--range {name.strip()}: '{rest}' is not LO:HI (two numbers)") from None


def state_partition(key: str, data: bytes, values: tuple, index: int, seed: int, n: int,
                    box: dict, outputs: tuple = (), cache=True) -> dict:
    """Partition ``index`` of a states sweep: ``n`` rows drawn from ``default_rng([seed,
    index])`` in ``box`` (:func:`state_box`), τ (and H, fd) from the compiled C.  Returns
    ``{"index", "rows", "parquet": bytes, "worker"}``; a pure function of its arguments."""
    c = _compiled(key, data, values, cache)
    N = c.N
    rng = np.random.default_rng([seed, index])
    state = []
    for kind in KINDS:
        b = np.asarray(box[kind], dtype=float)
        state.append(rng.uniform(b[:, 0], b[:, 1], size=(n, N)))
    q, dq, ddq = state
    with np.errstate(all="ignore"):
        tau = c.tau(q, dq, ddq)
        out = [q, dq, ddq, tau]
        if "H" in outputs:
            out.append(c.H(q).reshape(n, N * N))
        if "fd" in outputs:
            out.append(c.fd(q, dq, tau))
    block = np.concatenate(out, axis=1)
    names = columns(N, outputs)
    return {"index": index, "rows": n, "worker": _worker_address(),
            "parquet": _parquet(names, [block[:, k] for k in range(block.shape[1])])}


# ----------------------------------------------------------------------------------------------
# closed loops
# ----------------------------------------------------------------------------------------------
def scaled(model):
    """``model`` with body j's mass, first moment and inertia tensor multiplied by a new
    parameter ``kappa{j}`` (default 1): one model for every perturbed plant."""
    import dataclasses
    from types import MappingProxyType

    import symengine as se

    names = [f"kappa{j}" for j in range(1, model.N + 1)]
    taken = {str(s) for s in model.parameters} & set(names)
    if taken:
        raise InputError(f"{model.name}: a parameter is named {sorted(taken)[0]}, the name "
                         "sweep control gives the scale of a body", source=model.source)
    bodies = []
    for b, name in zip(model.bodies, names):
        k = se.Symbol(name)
        bodies.append(dataclasses.replace(
            b, mass=k * b.mass, first_moment=tuple(k * x for x in b.first_moment),
            inertia=tuple(tuple(k * x for x in row) for row in b.inertia)))
    defaults = dict(model.defaults)
    defaults.update({n: 1.0 for n in names})
    return dataclasses.replace(model, bodies=tuple(bodies), defaults=MappingProxyType(defaults))


def control_columns(N: int) -> list[str]:
    """``run, seed, k1..kN, k_dev, e_max, e_rms, e_final, ok, error``."""
    return ["run", "seed", *(f"k{j}" for j in range(1, N + 1)), "k_dev", "e_max", "e_rms",
            "e_final", "ok", "error"]


def factors(seed: int, run: int, N: int, perturb: float) -> np.ndarray:
    """k_j = 1 + P u_j of run ``run``, u from ``default_rng([seed, run])``."""
    return 1.0 + perturb * np.random.default_rng([seed, run]).uniform(-1.0, 1.0, N)


def control_partition(key: str, data: bytes, values: tuple, index: int, first: int, n: int,
                      seed: int, perturb: float, settings: dict, cache=True) -> dict:
    """Runs ``first .. first + n − 1`` of a closed-loop sweep (module docstring) on the scaled
    model (:func:`scaled`, sent as bytes): one row per run; a pure function of its arguments."""
    import warnings

    from anadyn.model.checks import UnrealisableInertiaWarning
    from anadyn.numeric.control import Sinusoid, Timofeev
    from anadyn.numeric.simulate import simulate

    dyn = _derived(key, data, cache)
    N = dyn.N
    s = settings
    nominal = {f"kappa{j}": 1.0 for j in range(1, N + 1)}
    traj = Sinusoid(s["q0"], s["amplitude"], 2 * math.pi / s["period"], 0.0, N=N)
    law = Timofeev(traj, omega=s["omega"], zeta=s["zeta"], params=nominal)
    rows: dict[str, list] = {c: [] for c in control_columns(N)}
    with warnings.catch_warnings():
        # a file's allowed unrealisable body: the driver said so once, not each run
        warnings.simplefilter("ignore", UnrealisableInertiaWarning)
        for run in range(first, first + n):
            k = factors(seed, run, N, perturb)
            plant = dict(values)
            plant.update({f"kappa{j}": float(k[j - 1]) for j in range(1, N + 1)})
            err, stats = "", (math.nan,) * 3
            try:
                with np.errstate(all="ignore"):
                    res = simulate(dyn, s["duration"], s["integrator"], rtol=s["rtol"],
                                   atol=s["atol"], params=plant, control=law,
                                   samples=s["samples"])
                x = res.x
                if not np.isfinite(x).all():
                    err = "the motion is not finite"
                else:
                    stats = (float(np.abs(x).max()), float(np.sqrt(np.mean(x ** 2))),
                             float(np.abs(x[-1]).max()))
            except (InputError, ArithmeticError) as e:
                err = " ".join(str(e).split()) or type(e).__name__
            rows["run"].append(run)
            rows["seed"].append(seed)
            for j in range(N):
                rows[f"k{j + 1}"].append(float(k[j]))
            rows["k_dev"].append(float(np.abs(k - 1.0).max()))
            for name, v in zip(("e_max", "e_rms", "e_final"), stats):
                rows[name].append(v)
            rows["ok"].append(not err)
            rows["error"].append(err)
    names = control_columns(N)
    return {"index": index, "rows": n, "worker": _worker_address(),
            "parquet": _parquet(names, [rows[c] for c in names])}


# ----------------------------------------------------------------------------------------------
# the cluster and the driver
# ----------------------------------------------------------------------------------------------
def _cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:
        return os.cpu_count() or 1


@contextmanager
def cluster(scheduler: str | None = None, workers: int | None = None,
            timeout: float = CONNECT_TIMEOUT) -> Iterator:
    """A ``distributed.Client``: of the scheduler at ``scheduler`` (an address such as
    ``tcp://host:8786``), or of a local cluster of ``workers`` processes (default: one per CPU),
    one thread each, closed at the end.  A scheduler that does not answer within ``timeout``
    seconds raises InputError."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler is not None:
        if workers is not None:
            raise InputError("--workers sizes a local cluster; with --scheduler the cluster "
                             "has its own workers")
        from distributed.comm import resolve_address

        try:
            resolve_address(scheduler)       # a malformed address: before any Client exists
            client = Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, ValueError, TypeError) as e:
            msg = " ".join(str(e).split()) or type(e).__name__
            raise InputError(f"--scheduler {scheduler}: cannot connect ({msg})") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers if workers is not None else _cpus()
    if n < 1:
        raise InputError(f"--workers must be at least 1, got {n}")
    local = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                         dashboard_address=None, silence_logs=logging.ERROR)
    try:
        client = Client(local, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        local.close()


@dataclass
class SweepResult:
    """What a sweep did: ``rows`` written in ``partitions`` files under ``out``; ``workers``
    in the cluster at the start, ``workers_used`` (addresses that computed a partition),
    ``retried`` (partitions computed again because their worker was lost while it ran them;
    None when the scheduler could not say), ``load_s`` (the workers loading — or building —
    the compiled library or derivation), ``wall_s`` (then submitting the partitions to the
    last file written) and ``rows_per_s`` = rows / wall_s."""

    kind: str
    robot: str
    out: Path
    rows: int
    partitions: int
    columns: list
    workers: int
    workers_used: list
    retried: int | None
    wall_s: float
    load_s: float = 0.0
    files: list = field(default_factory=list)

    @property
    def rows_per_s(self) -> float:
        return self.rows / self.wall_s if self.wall_s > 0 else math.inf

    def as_dict(self) -> dict:
        """The JSON object of ``anadyn sweep --json``."""
        return {"kind": self.kind, "robot": self.robot, "out": str(self.out),
                "rows": self.rows, "partitions": self.partitions, "columns": self.columns,
                "workers": self.workers, "workers_used": len(self.workers_used),
                "retried": self.retried, "load_s": self.load_s, "wall_s": self.wall_s,
                "rows_per_s": self.rows_per_s}

    def summary(self) -> str:
        """One line for the terminal."""
        plural = (lambda n, word: f"{n} {word}" + ("" if n == 1 else "s"))
        return (f"{self.robot}: {plural(self.rows, 'row')} in "
                f"{plural(self.partitions, 'partition')}, {len(self.workers_used)} of "
                f"{plural(self.workers, 'worker')}, {self.wall_s:.3g} s "
                f"({self.rows_per_s:.4g} rows/s); wrote {self.out}")


def _part(i: int) -> str:
    return f"part-{i:05d}.parquet"


def _suspicious(dask_scheduler=None, keys=()):
    """On the scheduler: how many times each task's worker was lost while it ran it."""
    out = {}
    for k in keys:
        ts = dask_scheduler.tasks.get(k)
        out[k] = 0 if ts is None else int(ts.suspicious)
    return out


def _drive(client, fn, tasks: list, load: tuple, out: Path, kind: str, robot: str,
           names: list, manifest: dict, progress: Callable | None,
           timeout: float | None) -> SweepResult:
    """Have every worker load its artefact (``load``: what, (key, bytes, values), cache), then
    submit one task per partition (``tasks``: argument tuples), write each result as it comes,
    then the manifest; remove partitions of an earlier, larger sweep in ``out`` and
    temporary files left behind."""
    from distributed import KilledWorker, as_completed

    from anadyn.files import atomic_write

    # the model's key stands for its bytes (argument 1)
    token = hashlib.blake2b(repr((fn.__name__, [a[:1] + a[2:] for a in tasks])).encode(),
                            digest_size=8).hexdigest()
    addresses = list(client.scheduler_info().get("workers", {}))
    workers = len(addresses)
    if not workers:
        raise InputError("the cluster has no workers")
    out.mkdir(parents=True, exist_ok=True)
    stale = out / "_sweep.json"
    if stale.exists():
        stale.unlink()
    start = time.perf_counter()
    # every worker loads its artefact (or builds it, once) before the partitions are timed
    what, (key, data, values), cache = load
    loads = [client.submit(load_on_worker, what, key, data, values, cache, workers=[w],
                           allow_other_workers=True, pure=False,
                           key=f"anadyn-load-{token}-{i}") for i, w in enumerate(addresses)]
    try:
        client.gather(loads)
    except (InputError, KilledWorker):
        raise
    except Exception as e:  # noqa: BLE001 - e.g. a worker without anadyn: say so on one line
        raise InputError(f"the workers could not load {robot}: {type(e).__name__}: "
                         f"{' '.join(str(e).split())}") from None
    finally:
        for f in loads:
            f.release()
    load_s = time.perf_counter() - start
    start = time.perf_counter()
    futures = [client.submit(fn, *a, key=f"anadyn-{kind}-{token}-{i:05d}", pure=False)
               for i, a in enumerate(tasks)]
    used: set = set()
    retried: int | None = 0
    done = rows = 0
    files = []
    try:
        batches = as_completed(futures, loop=client.loop, timeout=timeout).batches()
        for batch in batches:
            try:
                counts = client.run_on_scheduler(_suspicious, keys=[f.key for f in batch])
                retried = None if retried is None else retried + sum(counts.values())
            except Exception:  # noqa: BLE001 - a scheduler without anadyn cannot say
                retried = None
            for f in batch:
                r = f.result()
                files.append(atomic_write(out / _part(r["index"]), r["parquet"]))
                used.add(r["worker"])
                rows += r["rows"]
                done += 1
                f.release()
                if progress is not None:
                    progress(done, len(tasks))
    except TimeoutError:
        raise InputError(f"the sweep did not finish within {timeout:g} s") from None
    except KilledWorker as e:
        raise InputError(f"the cluster lost the workers of a partition too often "
                         f"({' '.join(str(e).split())})") from None
    finally:
        for f in futures:
            f.release()
    wall = time.perf_counter() - start
    keep = {_part(i) for i in range(len(tasks))}
    for p in out.iterdir():
        if (p.name.startswith("part-") and p.suffix == ".parquet" and p.name not in keep) or \
                (p.name.startswith(".part-") and p.name.endswith(".tmp")):
            p.unlink()
    manifest = {"format": FORMAT, "kind": kind, "robot": robot, **manifest, "columns": names,
                "partitions": [_part(i) for i in range(len(tasks))]}
    atomic_write(stale, json.dumps(manifest, indent=1) + "\n")
    return SweepResult(kind, robot, out, rows, len(tasks), names, workers, sorted(used),
                       retried, wall, load_s, sorted(files))


def _model(robot):
    from anadyn.model.library import load_robot
    from anadyn.model.model import Model

    return robot if isinstance(robot, Model) else load_robot(robot)


def _sizes(total: int, per: int) -> list[tuple[int, int]]:
    """(first, count) of each partition of ``total`` rows, ``per`` each (the last fewer)."""
    return [(a, min(per, total - a)) for a in range(0, total, per)]


def _client_or_cluster(client, scheduler, workers, connect_timeout):
    if client is not None:
        @contextmanager
        def given():
            yield client
        return given(), False
    return cluster(scheduler, workers, connect_timeout), scheduler is None


def sweep(robot, samples: int, out, *, seed: int = 0, ranges=None,
          outputs: Sequence[str] = (), values: Mapping[str, float] | None = None,
          partition_rows: int = PARTITION_ROWS, client=None, scheduler: str | None = None,
          workers: int | None = None, cache=True, progress: Callable | None = None,
          timeout: float | None = None, connect_timeout: float = CONNECT_TIMEOUT) -> SweepResult:
    """States of ``robot`` (a name, path or Model): ``samples`` rows of q, q̇, q̈, τ (and
    ``outputs`` "H", "fd") written as Parquet partitions under ``out`` (module docstring).

    ``ranges``: :func:`state_box`'s ``given``.  ``values``: the parameters (over the defaults).
    The cluster: ``client`` (a ``distributed.Client``), else the scheduler at ``scheduler``,
    else a local cluster of ``workers`` processes.  ``progress(done, total)`` is called after
    each partition written; ``timeout`` [s] bounds the wait for the results,
    ``connect_timeout`` [s] the wait for ``scheduler``.
    """
    model = _model(robot)
    if not (isinstance(samples, (int, np.integer)) and samples >= 1):
        raise InputError(f"--samples must be a positive number of rows, got {samples}")
    if partition_rows < 1:
        raise InputError(f"--partition-rows must be at least 1, got {partition_rows}")
    bad = [o for o in outputs if o not in OUTPUTS]
    if bad:
        raise InputError(f"--with {bad[0]}: expected {' or '.join(OUTPUTS)}")
    outputs = tuple(o for o in OUTPUTS if o in outputs)
    vals = model.parameter_values(values)
    box = state_box(model, ranges)
    from anadyn.store import model_key

    key, data = model_key(model), model_bytes(model)
    frozen = tuple(sorted(vals.items()))
    cache = str(cache) if not isinstance(cache, bool) else cache
    tasks = [(key, data, frozen, i, int(seed), n, box, outputs, cache)
             for i, (_, n) in enumerate(_sizes(int(samples), int(partition_rows)))]
    ctx, local = _client_or_cluster(client, scheduler, workers, connect_timeout)
    if local:                      # the workers share this machine's store: build it once here
        from anadyn.numeric.compiled import compile

        compile(model, vals, cache=cache)
    with ctx as c:
        return _drive(c, state_partition, tasks, ("compiled", (key, data, frozen), cache),
                      Path(out), "states", model.name,
                      columns(model.N, outputs),
                      {"seed": int(seed), "samples": int(samples),
                       "partition_rows": int(partition_rows), "ranges": box,
                       "outputs": list(outputs), "params": vals}, progress, timeout)


def sweep_control(robot, runs: int, perturb: float, out, *, seed: int = 0,
                  duration: float = 2.0, q0=None, amplitude=None, period: float = 2.0,
                  omega: float = 10.0, zeta: float = 1.0, samples: int = 201,
                  integrator: str = "dop853", rtol: float = 1e-8, atol: float = 1e-8,
                  values: Mapping[str, float] | None = None, partition_rows: int = CONTROL_ROWS,
                  client=None, scheduler: str | None = None, workers: int | None = None,
                  cache=True, progress: Callable | None = None, timeout: float | None = None,
                  connect_timeout: float = CONNECT_TIMEOUT) -> SweepResult:
    """``runs`` closed loops of Timofeev's law on plants perturbed by ``perturb`` (module
    docstring), one row per run, as Parquet partitions under ``out``.  ``q0`` (centre) and
    ``amplitude`` (default 0.5 rad, 0.1 m) of the programmed sinusoid, its ``period`` [s]; the
    gains A = 2ζω E, B = ω² E; ``samples`` times over [0, ``duration``] for the statistics;
    ``integrator`` as :func:`anadyn.numeric.simulate.simulate`.  The cluster and the rest as
    :func:`sweep`.
    """
    from anadyn.numeric.simulate import INTEGRATORS

    model = _model(robot)
    N = model.N
    if not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise InputError(f"--runs must be a positive number of runs, got {runs}")
    if not (math.isfinite(perturb) and 0 <= perturb < 1):
        raise InputError(f"--perturb must be at least 0 and below 1 (k = 1 ± P), got {perturb:g}")
    for name, x in (("--duration", duration), ("--period", period), ("--omega", omega),
                    ("--zeta", zeta)):
        if not (math.isfinite(x) and x > 0):
            raise InputError(f"{name} must be a positive number, got {x:g}")
    if samples < 2:
        raise InputError(f"--samples must be at least 2, got {samples}")
    if integrator not in INTEGRATORS:
        raise InputError(f"--integrator expects one of {', '.join(INTEGRATORS)}, "
                         f"got '{integrator}'")
    if partition_rows < 1:
        raise InputError(f"--partition-rows must be at least 1, got {partition_rows}")
    amp = [0.1 if b.joint.type.name == "prismatic" else 0.5 for b in model.bodies] \
        if amplitude is None else [float(a) for a in np.broadcast_to(amplitude, (N,))]
    centre = [0.0] * N if q0 is None else [float(a) for a in np.broadcast_to(q0, (N,))]
    plant = scaled(model)
    vals = model.parameter_values(values)
    from anadyn.model.checks import check_physical

    check_physical(model, vals)
    from anadyn.store import model_key

    key, data = model_key(plant), model_bytes(plant)
    settings = {"q0": centre, "amplitude": amp, "period": float(period), "omega": float(omega),
                "zeta": float(zeta), "duration": float(duration), "samples": int(samples),
                "integrator": integrator, "rtol": float(rtol), "atol": float(atol)}
    frozen = tuple(sorted(vals.items()))
    cache = str(cache) if not isinstance(cache, bool) else cache
    tasks = [(key, data, frozen, i, first, n, int(seed), float(perturb), settings, cache)
             for i, (first, n) in enumerate(_sizes(int(runs), int(partition_rows)))]
    ctx, local = _client_or_cluster(client, scheduler, workers, connect_timeout)
    if local:
        from anadyn.derivation import derive

        derive(plant, cache=cache)
    with ctx as c:
        return _drive(c, control_partition, tasks, ("derived", (key, data, frozen), cache),
                      Path(out), "control", model.name,
                      control_columns(N),
                      {"seed": int(seed), "runs": int(runs), "perturb": float(perturb),
                       "partition_rows": int(partition_rows), "settings": settings,
                       "params": vals}, progress, timeout)
