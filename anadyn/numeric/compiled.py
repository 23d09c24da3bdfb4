"""``anadyn.compile``: the generated C of a derivation, compiled, cached and called on batches.

:func:`compile` returns a :class:`Compiled` whose functions take NumPy arrays of shape ``(N,)``
(one state) or ``(B, N)`` (a batch) and run the generated C over the whole batch in one call:

    tau(q, dq, ddq)   Q = H(q) q̈ + h(q, q̇) + G(q)  (form 1)          → (B, N)
    H(q)              the inertia matrix (composite subsystems)         → (B, N, N)
    h(q, dq)          h of form 2;  G(q) gravity forces                 → (B, N)
    h3(q, dq)         h of form 3; gyro(q, dq) the gyroscopic forces    → (B, N)
    C(q, dq)          the Christoffel matrix, h = C q̇                  → (B, N, N)
    fd(q, dq, Q)      q̈ = H⁻¹(Q − h − G − F) (unrolled LDLᵀ)           → (B, N)
    F(dq)             the joints' friction F(q̇) (zeros without)        → (B, N)
    fk(q)             the tip frame's pose T(q)                         → (B, 4, 4)
    jacobian(q)       its geometric Jacobian J(q) (LOCAL_WORLD_ALIGNED) → (B, 6, N)
    Jdot_dq(q, dq)    J̇ q̇, the tip's acceleration at q̈ = 0           → (B, 6)
    tau_derivatives(q, dq, ddq)   (∂τ/∂q, ∂τ/∂q̇)                       → 2 × (B, N, N)
    fd_derivatives(q, dq, Q)      (∂q̈/∂q, ∂q̈/∂q̇, H⁻¹)                 → 3 × (B, N, N)

and the extras ``Ek(q, dq)``, ``Ep(q)``, ``power(q, dq, ddq)``, ``power_nogyro(q, dq, ddq)``
(→ (B,)), ``joint_F(q, dq, ddq)``, ``joint_M(q, dq, ddq)`` (→ (B, N, 3): force on body j from
body j−1 and its moment about the pole, base frame).  τ, H, h, G and q̈ are one library,
compiled at once; form 3's long functions (h3, gyro, C) and the extras are libraries of their
own, compiled on first use, and so are the friction F of a model with friction, the tip
kinematics and the derivatives.  With drives
τ includes the armature and the friction and H the armature.

The library is built with the system C compiler (``$CC`` or ``cc``) from the programs of the
sealed derivation: the scalar functions of the C backend and, as batch entry points, their
vectorised versions (:mod:`anadyn.codegen.c_simd`: blocks of 8 states through one ``omp simd``
loop, libmvec's vector sin/cos; ``-std=gnu99 -O3 -march=native -fopenmp-simd``, ``-lmvec
-lm``), or — where the compiler or the C library cannot build those, or with ``simd=False`` —
a plain loop over the scalar functions (C99, ``-O2``).  It is loaded with :mod:`ctypes` and
kept in the derivation's entry of the store (:mod:`anadyn.store`; the folder's name hashes the
compiler, the flags and the CPU) with a manifest (joint count, parameter order, functions and
shapes, ``batch``): a later ``compile`` of the same robot loads it without deriving or
compiling again — it does not even read the derivation.  Without a compiler the NumPy backend
is used instead, with a warning.  Bad shapes, unknown or missing parameter names raise
``ValueError`` (:class:`~anadyn.errors.InputError`).
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path
from typing import Mapping

import numpy as np

from anadyn.errors import InputError

MANIFEST = 1
MAIN = ("tau", "H", "h", "G", "fd")
FORM3 = ("h3", "gyro", "C")
EXTRA = ("Ek", "Ep", "power", "power_nogyro", "joint_F", "joint_M")
# the libraries of one robot, by folder suffix: the equations of motion are compiled at once,
# form 3's (long) functions and the extras on first use
DRIVES = ("F",)          # the friction vector, for a model with friction (on first use)
KINEMATICS = ("fk", "jacobian", "fk_jacobian", "Jdot_dq")
DERIVATIVES = ("tau_derivatives", "fd_derivatives")
GROUPS = {"": MAIN, "-form3": FORM3, "-extras": EXTRA, "-drives": DRIVES,
          "-kinematics": KINEMATICS, "-derivatives": DERIVATIVES}
GROUP_OF = {f: tag for tag, names in GROUPS.items() for f in names}
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared")
# the vectorised batch entry points (anadyn.codegen.c_simd) and the scalar functions they call
# for the last states of a batch; GNU C for its contraction of a*b + c into fused multiply-adds
SIMD_FLAGS = ("-std=gnu99", "-O3", "-march=native", "-fopenmp-simd", "-fPIC", "-shared")


def _compiler(cc=None) -> str | None:
    cc = cc or os.environ.get("CC") or "cc"
    return shutil.which(cc)


class _Library:
    """One compiled library: its ctypes handle and, per function, (inputs, output shape)."""

    def __init__(self, folder: Path, manifest: dict):
        import ctypes

        self.folder = folder
        self.manifest = manifest
        self.lib = ctypes.CDLL(str(folder / manifest["lib"]))
        self.functions = {}
        dp = ctypes.POINTER(ctypes.c_double)
        for name, spec in manifest["functions"].items():
            f = getattr(self.lib, f"{manifest['prefix']}_{name}_batch")
            f.restype = None
            shapes = [tuple(s) for s in spec.get("parts", [spec["shape"]])]
            f.argtypes = [ctypes.c_long] + [dp] * (len(spec["inputs"]) + len(shapes) + 1)
            self.functions[name] = (f, tuple(spec["inputs"]), shapes)
        self._dp = dp

    def call(self, name, arrays, p):
        """Run the batch C function ``name`` over ``arrays`` (each (n, N), the inputs in the
        function's order) and the parameter vector ``p``; returns the (n, *shape) output, or a
        tuple of them for a function with several."""
        f, inputs, shapes = self.functions[name]
        n = arrays[0].shape[0]
        outs = [np.empty((n, *shape)) for shape in shapes]
        ptr = [a.ctypes.data_as(self._dp) for a in arrays]
        f(n, *ptr, *(o.ctypes.data_as(self._dp) for o in outs), p.ctypes.data_as(self._dp))
        return outs[0] if len(outs) == 1 else tuple(outs)


def _read_manifest(folder: Path, key: str):
    try:
        m = json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(m, dict) or m.get("format") != MANIFEST or m.get("key") != key or \
            not (folder / str(m.get("lib", ""))).is_file():
        return None
    return m


def _build_library(dyn, progs, folder: Path, cc: str, key: str, tag: str,
                   simd: bool = True) -> Path:
    """Write, compile and keep the library of ``progs`` in ``folder`` (atomically: built in a
    temporary folder beside it and renamed; if another process got there first, its is kept).

    With ``simd`` the batch entry points are the vectorised ones of :mod:`anadyn.codegen.c_simd`
    (compiled with its flags, :data:`SIMD_FLAGS`, and libmvec); where that build fails (a
    compiler without ``-fopenmp-simd`` or ``-march=native``, no libmvec) the plain loop of
    :func:`~anadyn.codegen.c_backend.render_batch` with :data:`FLAGS`.  The manifest's
    ``batch`` says which: ``"simd"`` or ``"loop"``."""
    from anadyn.codegen import c_simd
    from anadyn.codegen.c_backend import c_name, render, render_batch

    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        stem, h, c = render(dyn, progs)
        (tmp / f"{stem}.h").write_text(h)
        (tmp / f"{stem}.c").write_text(c)
        lib = f"{stem}{tag}.so"
        builds = []
        if simd:
            (tmp / f"{stem}_simd.c").write_text(c_simd.render(dyn, progs, stem))
            builds.append(("simd", [cc, *SIMD_FLAGS, str(tmp / f"{stem}.c"),
                                    str(tmp / f"{stem}_simd.c"), "-o", str(tmp / lib),
                                    *c_simd.LIBS]))
        (tmp / f"{stem}_batch.c").write_text(render_batch(dyn, progs, stem))
        builds.append(("loop", [cc, *FLAGS, str(tmp / f"{stem}.c"), str(tmp / f"{stem}_batch.c"),
                                "-o", str(tmp / lib), "-lm"]))
        for batch, cmd in builds:
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode == 0:
                break
        else:
            raise RuntimeError(f"the C compiler failed: {' '.join(cmd)}\n{res.stderr}")
        manifest = {"format": MANIFEST, "key": key, "prefix": c_name(dyn.model.name),
                    "lib": lib, "batch": batch, "N": dyn.N,
                    "params": [str(s) for s in dyn.params],
                    "functions": {p.name: {"inputs": list(p.inputs), "shape": list(p.shape),
                                           **({"parts": [list(sh) for _, sh in p.parts]}
                                              if p.parts else {})}
                                  for p in progs}}
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=1))
        try:
            os.rename(tmp, folder)
        except OSError:                  # another process kept its library first: use that one
            if _read_manifest(folder, key) is None:
                shutil.rmtree(folder, ignore_errors=True)
                os.rename(tmp, folder)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return folder


def _cpu() -> str:
    """What a ``-march=native`` library depends on: the machine and its CPU's model and
    feature flags (``/proc/cpuinfo`` where there is one), so that a store shared between
    machines never loads a library built for another CPU."""
    import platform

    text = platform.machine() + platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith(("model name", "flags", "Features", "CPU part")):
                    text += line
                elif not line.strip():
                    break                  # the first processor's block is enough
    except OSError:
        pass
    return text


class Compiled:
    """The compiled functions of one robot with its parameter values bound (module docstring).

    ``backend`` is ``"c"`` or ``"numpy"``; ``params`` the parameter names in the order of
    ``p``; ``values`` their values; ``batch`` ``"simd"`` or ``"loop"`` (module docstring).
    :meth:`with_values` rebinds the parameters.
    """

    def __init__(self, model, values, *, main, loader, fallback=None):
        self.model = model
        self.N = model.N
        self.values = model.parameter_values(values)
        self._main = main                  # a _Library, or None with the NumPy fallback
        self._libs = {"": main}            # loaded libraries by group (shared by with_values)
        self._loader = loader              # tag -> _Library, for the groups built on first use
        self._extras = None
        self._fallback = fallback          # (Evaluator, ExtraEvaluator factory) without C
        names = main.manifest["params"] if main is not None else \
            [str(s) for s in fallback[0].dyn.params]
        self.params = tuple(names)
        self.p = np.array([self.values[k] for k in names] or [0.0], dtype=float)
        self.backend = "c" if main is not None else "numpy"
        # the batch entry points of the main library: "simd" (vectorised across states,
        # anadyn.codegen.c_simd), "loop" (the scalar function per state) or None (NumPy)
        self.batch = main.manifest.get("batch", "loop") if main is not None else None

    def with_values(self, values: Mapping[str, float] | None = None) -> "Compiled":
        """The same library with other parameter values (the model's defaults, then ``values``)."""
        new = object.__new__(Compiled)
        new.__dict__.update(self.__dict__)
        new.values = self.model.parameter_values(values)
        new.p = np.array([new.values[k] for k in self.params] or [0.0], dtype=float)
        return new

    def __repr__(self) -> str:
        return (f"<anadyn.compile of {self.model.name}: N = {self.N}, backend {self.backend}, "
                f"parameters {', '.join(self.params) or 'none'}>")

    # -- arguments ----------------------------------------------------------------------------
    def _states(self, fname, names, arrays):
        out = []
        batch = None
        for name, a in zip(names, arrays):
            x = np.asarray(a, dtype=float)
            if x.ndim not in (1, 2) or x.shape[-1] != self.N:
                raise InputError(f"{fname}: {name} must have shape ({self.N},) or (B, {self.N}), "
                                 f"got {x.shape}")
            if batch is None:
                batch = x.shape if x.ndim == 2 else None
                single = x.ndim == 1
            if (x.ndim == 1) != single or (x.ndim == 2 and x.shape != batch):
                raise InputError(f"{fname}: the arguments must all be single states or batches "
                                 f"of the same size, got shapes "
                                 f"{', '.join(str(np.shape(b)) for b in arrays)}")
            out.append(np.ascontiguousarray(x.reshape(-1, self.N)))
        return out, single

    def _run(self, fname, names, arrays, extra=False):
        xs, single = self._states(fname, names, arrays)
        if self._main is None:
            res = self._numpy(fname, [x for x in xs], extra)
        else:
            res = self._library(GROUP_OF[fname]).call(fname, xs, self.p)
        if extra and fname in ("Ek", "Ep", "power", "power_nogyro"):
            res = res[:, 0]
        elif extra:
            res = res.reshape(res.shape[0], self.N, 3)
        if isinstance(res, tuple):
            return tuple(r[0] for r in res) if single else res
        return res[0] if single else res

    def _library(self, tag: str):
        lib = self._libs.get(tag)
        if lib is None:
            lib = self._libs[tag] = self._loader(tag)
        return lib

    def _numpy(self, fname, xs, extra):
        ev, make_extra = self._fallback
        if not extra:
            return getattr(ev.module, fname)(*xs, self.p)
        if self._extras is None:
            self._extras = make_extra()
        return getattr(self._extras.module, fname)(*xs, self.p)

    # -- the equations of motion ----------------------------------------------------------------
    def tau(self, q, dq, ddq):
        """Q = H(q) q̈ + h(q, q̇) + G(q)."""
        return self._run("tau", ("q", "dq", "ddq"), (q, dq, ddq))

    def H(self, q):
        """The inertia matrix H(q), (…, N, N)."""
        return self._run("H", ("q",), (q,)).reshape(*np.shape(q)[:-1], self.N, self.N)

    def h(self, q, dq):
        """h(q, q̇) of form 2."""
        return self._run("h", ("q", "dq"), (q, dq))

    def G(self, q):
        """The generalized gravity forces G(q)."""
        return self._run("G", ("q",), (q,))

    def h3(self, q, dq):
        """h of form 3, Σ c_jkl q̇_k q̇_l."""
        return self._run("h3", ("q", "dq"), (q, dq))

    def gyro(self, q, dq):
        """The gyroscopic forces g(q, q̇) (Σ g_j q̇_j = 0)."""
        return self._run("gyro", ("q", "dq"), (q, dq))

    def C(self, q, dq):
        """The Christoffel matrix C(q, q̇), h = C q̇, (…, N, N)."""
        return self._run("C", ("q", "dq"), (q, dq)).reshape(*np.shape(q)[:-1], self.N, self.N)

    def fd(self, q, dq, Q):
        """Forward dynamics q̈ = H⁻¹(Q − h − G − F), H with the armature."""
        return self._run("fd", ("q", "dq", "Q"), (q, dq, Q))

    def F(self, dq):
        """The joints' friction F(q̇), F_j = F_v,j q̇_j + F_c+,j [q̇_j > 0] − F_c−,j [q̇_j < 0]
        (zeros for a model without friction)."""
        if not self.model.has_friction:
            x = np.asarray(dq, dtype=float)
            self._states("F", ("dq",), (dq,))
            return np.zeros(x.shape)
        return self._run("F", ("dq",), (dq,))

    # -- kinematics of the tip frame and derivatives ---------------------------------------------
    def fk(self, q):
        """The pose T(q) of the tip frame, (…, 4, 4) (rotation, origin; base frame)."""
        return self._run("fk", ("q",), (q,))

    def jacobian(self, q):
        """The tip frame's geometric Jacobian J(q), (…, 6, N): rows 0–2 the velocity of its
        origin, rows 3–5 the angular velocity, base frame (LOCAL_WORLD_ALIGNED)."""
        return self._run("jacobian", ("q",), (q,))

    def fk_jacobian(self, q):
        """(T(q), J(q)) in one call: (…, 4, 4) and (…, 6, N)."""
        return self._run("fk_jacobian", ("q",), (q,))

    def Jdot_dq(self, q, dq):
        """J̇ q̇, (…, 6): the tip's acceleration (linear, angular) at q̈ = 0."""
        return self._run("Jdot_dq", ("q", "dq"), (q, dq))

    def tau_derivatives(self, q, dq, ddq):
        """(∂τ/∂q, ∂τ/∂q̇), each (…, N, N), element (i, k) = ∂τ_i/∂x_k (∂τ/∂q̈ = H)."""
        return self._run("tau_derivatives", ("q", "dq", "ddq"), (q, dq, ddq))

    def fd_derivatives(self, q, dq, Q):
        """(∂q̈/∂q, ∂q̈/∂q̇, H⁻¹ = ∂q̈/∂Q), each (…, N, N), at q̈ = fd(q, q̇, Q)."""
        return self._run("fd_derivatives", ("q", "dq", "Q"), (q, dq, Q))

    # -- the extras -----------------------------------------------------------------------------
    def Ek(self, q, dq):
        """Kinetic energy E_k."""
        return self._run("Ek", ("q", "dq"), (q, dq), extra=True)

    def Ep(self, q):
        """Potential energy E_p (zero at the base origin)."""
        return self._run("Ep", ("q",), (q,), extra=True)

    def power(self, q, dq, ddq):
        """Drive power Σ Q_j q̇_j."""
        return self._run("power", ("q", "dq", "ddq"), (q, dq, ddq), extra=True)

    def power_nogyro(self, q, dq, ddq):
        """The drive power with the gyroscopic forces dropped (the same number)."""
        return self._run("power_nogyro", ("q", "dq", "ddq"), (q, dq, ddq), extra=True)

    def joint_F(self, q, dq, ddq):
        """F_j, force on body j from body j−1, base frame, (…, N, 3)."""
        return self._run("joint_F", ("q", "dq", "ddq"), (q, dq, ddq), extra=True)

    def joint_M(self, q, dq, ddq):
        """M_j, moment on body j from body j−1 about the pole O_j, base frame, (…, N, 3)."""
        return self._run("joint_M", ("q", "dq", "ddq"), (q, dq, ddq), extra=True)


def compile(robot, values: Mapping[str, float] | None = None, *, cache=True, cc=None,
            progress=None, simd: bool = True) -> Compiled:
    """Compile the equations of ``robot`` (a built-in name, a description's path, a
    :class:`~anadyn.model.model.Model` or a derived :class:`~anadyn.derivation.Dynamics`) and bind
    the parameter ``values`` (the model's defaults fill the rest).

    ``cache``: True (the default folder, :mod:`anadyn.store`), a folder, or False (build in a
    temporary folder, keep nothing).  ``cc``: the C compiler (default ``$CC`` or ``cc``).
    ``simd``: vectorised batch entry points where the compiler builds them (the default), else
    the plain loop (``Compiled.batch`` says which the libraries use).
    """
    from anadyn.derivation import Dynamics, derive
    from anadyn.model.model import Model

    dyn = robot if isinstance(robot, Dynamics) else None
    if dyn is not None:
        model = dyn.model
    elif isinstance(robot, Model):
        model = robot
    else:
        from anadyn.model.library import load_robot

        model = load_robot(robot)
    model.parameter_values(values)          # misspelled or missing names: before any work
    compiler = _compiler(cc)

    def derived():
        nonlocal dyn
        if dyn is None:
            dyn = derive(model, cache=None if cache is False else cache, progress=progress)
        return dyn

    if compiler is None:
        warnings.warn("anadyn.compile: no C compiler found ($CC or cc); using the NumPy backend "
                      "(slower)", RuntimeWarning, stacklevel=2)
        from anadyn.numeric.evaluate import Evaluator
        from anadyn.numeric.extras import ExtraEvaluator

        d = derived()
        ev = Evaluator(d, values)
        return Compiled(model, values, main=None, loader=None,
                        fallback=(ev, lambda: ExtraEvaluator(d, ev.values)))

    from anadyn.store import Store, model_key

    if cache is False:               # kept for this process only
        import atexit

        root = Path(tempfile.mkdtemp(prefix="anadyn-compile-"))
        atexit.register(shutil.rmtree, root, True)
    else:
        root = Store(None if cache is True else cache).entry(model)
    build = [compiler, *FLAGS] + ([*SIMD_FLAGS, _cpu()] if simd else [])
    flags = hashlib.blake2b(" ".join(build).encode(), digest_size=6).hexdigest()
    key = model_key(model)

    def library(tag: str, names):
        folder = root / f"c-{flags}{tag}"
        manifest = _read_manifest(folder, key)
        if manifest is not None:
            try:
                return _Library(folder, manifest)
            except (OSError, AttributeError):       # a damaged entry: build it again
                shutil.rmtree(folder, ignore_errors=True)
        d = derived()
        if tag == "-extras":
            from anadyn.codegen.c_backend import programs

            progs = [p for p in programs(d, extras=True, names=()) if p.name in names]
        else:
            progs = [d.program(n) for n in names]
        _build_library(d, progs, folder, compiler, key, tag, simd)
        return _Library(folder, _read_manifest(folder, key))

    return Compiled(model, values, main=library("", MAIN),
                    loader=lambda tag: library(tag, GROUPS[tag]))
