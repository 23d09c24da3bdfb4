"""The compiled Taylor integrator: the tape of a :class:`~anadyn.numeric.taylor.TaylorSystem`
printed as C (:mod:`anadyn.codegen.c_taylor`), compiled with the system C compiler and called
through :mod:`ctypes` — one call integrates a whole interval (the step loop, the step-size
control and the dense output run in C; no Python per step).

The recurrences are those of :mod:`anadyn.numeric.taylor` (the NumPy tape stays the fallback
without a compiler, and the independent check in the tests): for order k the coefficient of
every node of the straight-line program of H, h, G (and F, and a control law) lifted to
truncated power series, then q̈_k = H₀⁻¹(r_k − Σ_{j=1}^{k} H_j q̈_{k−j}) by a Cholesky
factorisation H₀ = L Lᵀ done once per step.

The library's text is a pure function of the tape (parameter values are constants of the
tape); it is compiled once and kept in the store (:mod:`anadyn.store`) under
``<root>/derived-<FORMAT>/<fingerprint>/taylor-c/<hash of the source and the compiler>/``, and
loaded from there by a later process.  :func:`compiled_tape` returns None when there is no C
compiler (``$CC`` or ``cc``).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from anadyn.errors import InputError

__all__ = ["CompiledTape", "compiled_tape", "source"]

FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared")
_LOADED: dict = {}            # digest -> CompiledTape's ctypes library, for this process
_DP = ctypes.POINTER(ctypes.c_double)
_LP = ctypes.POINTER(ctypes.c_long)


def source(system) -> str:
    """The C text of ``system``'s integrator (:func:`anadyn.codegen.c_taylor.render`)."""
    from anadyn.codegen.c_taylor import render

    tape = system.tape
    return render(tape.nodes, tape.ONE, N=system.N, q_in=system.q_in, dq_in=system.dq_in,
                  exo_in=[system.exo[k] for k in system.exo], H=system.H_idx.tolist(),
                  r=system.r, title=system.dyn.model.title or system.dyn.model.name,
                  description=system.describe())


def _build(text: str, folder: Path, cc: str) -> Path:
    """Compile ``text`` into ``folder/taylor.so`` (built beside it and renamed: atomic)."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        (tmp / "taylor.c").write_text(text)
        cmd = [cc, *FLAGS, str(tmp / "taylor.c"), "-o", str(tmp / "taylor.so"), "-lm"]
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            raise RuntimeError(f"the C compiler failed: {' '.join(cmd)}\n{res.stderr}")
        try:
            os.rename(tmp, folder)
        except OSError:                # another process kept its library first: use that one
            if not (folder / "taylor.so").is_file():
                shutil.rmtree(folder, ignore_errors=True)
                os.rename(tmp, folder)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return folder / "taylor.so"


def _load(path: Path):
    lib = ctypes.CDLL(str(path))
    lib.anadyn_taylor_work_size.restype = ctypes.c_long
    lib.anadyn_taylor_work_size.argtypes = [ctypes.c_int]
    lib.anadyn_taylor_coefficients.restype = ctypes.c_int
    lib.anadyn_taylor_coefficients.argtypes = [_DP, _DP, ctypes.c_int, _DP, _DP]
    lib.anadyn_taylor_integrate.restype = ctypes.c_int
    vp = ctypes.c_void_p            # arrays passed by address (ndarray.ctypes.data): cheap
    lib.anadyn_taylor_integrate.argtypes = [
        vp, ctypes.c_double, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_double,
        ctypes.c_double, ctypes.c_long, _LP, vp, vp, vp, ctypes.c_long, _LP, vp, vp]
    return lib


def compiled_tape(system, cc=None, cache=True) -> "CompiledTape | None":
    """The compiled integrator of ``system``, or None without a C compiler.

    ``cache``: True (the default store), a folder, or False (compiled in a temporary folder,
    kept for this process only).  A compiler that fails raises RuntimeError.
    """
    from anadyn.numeric.compiled import _compiler

    compiler = _compiler(cc)
    if compiler is None:
        return None
    text = source(system)
    digest = hashlib.blake2b("\0".join([text, compiler, *FLAGS]).encode(),
                             digest_size=12).hexdigest()
    lib = _LOADED.get(digest)
    if lib is None:
        if cache is False:
            import atexit

            root = Path(tempfile.mkdtemp(prefix="anadyn-taylor-"))
            atexit.register(shutil.rmtree, root, True)
        else:
            from anadyn.store import Store

            root = Store(None if cache is True else cache).base / "taylor-c"
        folder = root / digest
        path = folder / "taylor.so"
        if not path.is_file():
            try:
                path = _build(text, folder, compiler)
            except OSError:             # the store cannot be written: build for this process
                import atexit

                tmp = Path(tempfile.mkdtemp(prefix="anadyn-taylor-"))
                atexit.register(shutil.rmtree, tmp, True)
                folder = tmp / digest
                path = _build(text, folder, compiler)
        try:
            lib = _load(path)
        except OSError:                 # a damaged entry: build it again
            shutil.rmtree(folder, ignore_errors=True)
            lib = _load(_build(text, folder, compiler))
        _LOADED[digest] = lib
    return CompiledTape(lib, system)


class CompiledTape:
    """The C integrator of one :class:`~anadyn.numeric.taylor.TaylorSystem` (module docstring).

    :meth:`coefficients` gives one step's Taylor coefficients of the state (and the node
    table), :meth:`integrate` a whole interval in C.
    """

    def __init__(self, lib, system):
        self.lib = lib
        self.N = system.N
        self.n = system.tape.n
        self.exo = list(system.exo)
        self._work: dict = {}

    def work(self, K: int) -> np.ndarray:
        """The work array for order K (the first n (K+1) entries: the node coefficients)."""
        W = self._work.get(K)
        if W is None:
            W = self._work[K] = np.zeros(self.lib.anadyn_taylor_work_size(K))
        return W

    def coefficients(self, q, dq, K: int, exo=None, t: float = 0.0):
        """(Y, T): the coefficients (K+1, 2N) of y = (q, q̇) and the node table (n, K+1) of one
        step (orders 0..K−1 of the nodes are computed); ``exo``: {name: (K+1,) coefficients}
        of the exogenous inputs.  H₀ not positive definite raises InputError."""
        N = self.N
        y = np.ascontiguousarray(np.r_[np.asarray(q, float), np.asarray(dq, float)])
        E = None
        if self.exo:
            E = np.ascontiguousarray(np.array([exo[k] for k in self.exo], dtype=float)
                                     .reshape(len(self.exo), K + 1))
        Y = np.empty((K + 1, 2 * N))
        W = self.work(K)
        rc = self.lib.anadyn_taylor_coefficients(
            y.ctypes.data_as(_DP), None if E is None else E.ctypes.data_as(_DP), K,
            Y.ctypes.data_as(_DP), W.ctypes.data_as(_DP))
        if rc:
            raise InputError(f"the inertia matrix is not positive definite at t = {t:g} "
                             "(check the parameter values)")
        return Y, W[:self.n * (K + 1)].reshape(self.n, K + 1)

    def integrate(self, t0: float, t1: float, y0, K: int, rtol: float, atol: float,
                  step: float | None, max_step: float, t_eval=None, progress=None,
                  max_steps: int = 10_000_000, chunk: int = 4096):
        """Integrate from t0 to t1 > t0 from y0 = (q, q̇) (no exogenous inputs): returns
        (t, y, step sizes) with the states at ``t_eval`` (default: at the step ends).

        C runs at most ``chunk`` steps per call (64 with ``progress``, called after each)."""
        N2 = 2 * self.N
        ty = np.empty(N2 + 1)
        ty[0] = t0
        ty[1:] = y0
        te = None if t_eval is None else np.ascontiguousarray(t_eval, dtype=float)
        ts, ys = [], []
        pos = ctypes.c_long(0)
        if te is not None:
            while pos.value < len(te) and te[pos.value] <= t0:
                if te[pos.value] == t0:
                    ts.append(t0)
                    ys.append(ty[1:].copy())
                pos.value += 1
            y_eval = np.zeros((len(te), N2))
            n_before = len(ts)
        else:
            ts.append(float(t0))
            ys.append(ty[1:].copy())
        chunk = 64 if progress is not None else chunk
        cap = min(chunk, max_steps)
        sizes_buf = np.empty(cap)
        ends = None if te is not None else np.empty((cap, N2))
        W = self.work(K)
        taken = ctypes.c_long(0)
        sizes = []
        steps = 0
        first = pos.value
        while True:
            cap = min(chunk, max_steps - steps)
            if cap <= 0:
                raise InputError(f"Taylor integrator: more than {max_steps} steps")
            rc = self.lib.anadyn_taylor_integrate(
                ty.ctypes.data, float(t1), K, rtol, atol, 0.0 if step is None else float(step),
                max_step, cap, ctypes.byref(taken), sizes_buf.ctypes.data,
                None if ends is None else ends.ctypes.data, None if te is None else te.ctypes.data,
                0 if te is None else len(te), ctypes.byref(pos),
                None if te is None else y_eval.ctypes.data, W.ctypes.data)
            n = taken.value
            sizes.extend(sizes_buf[:n].tolist())
            if ends is not None:
                ys.extend(ends[:n].copy())
                acc = ts[-1]
                for h in sizes_buf[:n].tolist():      # t_{j+1} = t_j + h_j, as in C
                    acc = acc + h
                    ts.append(acc)
            steps += n
            if progress is not None:
                progress(float(ty[0]))
            if rc == 0:
                break
            if rc == 1:
                continue
            t = float(ty[0])
            if rc == 2:
                raise InputError(f"the inertia matrix is not positive definite at t = {t:g} "
                                 "(check the parameter values)")
            if rc == 3:
                raise InputError(f"Taylor integrator: step size not positive at t = {t:g}")
            raise InputError(f"Taylor integrator: the solution blew up at t = {t:g}")
        if te is not None:
            ts = ts[:n_before] + te[first:pos.value].tolist()
            Y = np.concatenate([np.array(ys).reshape(-1, N2), y_eval[first:pos.value]])
        else:
            Y = np.array(ys).reshape(-1, N2)
        return np.array(ts), Y, sizes
