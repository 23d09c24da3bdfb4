"""The Taylor-series (power-series) method for the second problem of dynamics.

The paper recommends its second form for the Cauchy problem, solved by power series in time.  On
a step from t₀ every quantity u(t₀ + τ) = Σ_k u_k τ^k is carried as its Taylor coefficients
u_0 … u_K, and the coefficients of the state follow from the equations of motion one order at a
time:

    q_{k+1} = q̇_k / (k + 1),        q̇_{k+1} = q̈_k / (k + 1),
    q̈_k     = H_0⁻¹ ( r_k − Σ_{j=1}^{k} H_j q̈_{k−j} ),     r = Q − h − G,

the last line being the solve H(t) q̈(t) = r(t) in truncated power series (the coefficient of τ^k
of H q̈ = r), with H_0 = H(q(t₀)) factored **numerically** once per step (LAPACK's Cholesky,
H_0 = L Lᵀ, and H_0⁻¹ = L⁻ᵀ L⁻¹ reused for all K orders).  This series solve is its own
algorithm — it is not the symbolic unrolled LDLᵀ of :mod:`anadyn.numeric.forward`, which gives q̈
at one state, not the coefficients of q̈(t₀ + τ).  The
coefficients of H, h, G (and of the control law Q) at order k come from **Taylor-mode
arithmetic over anadyn's own named definitions**: every definition is compiled into a *tape* of
operations on truncated series (:class:`Tape`), each with its recurrence — no finite differences:

    sum of products   w = c₀ + Σ_i c_i a_i b_i
                          w_k = c₀[k=0] + Σ_i c_i Σ_{j=0}^{k} a_{i,j} b_{i,k−j}
    sine and cosine   s = sin u, c = cos u
                          s_k = (1/k) Σ_{j=1}^{k} j u_j c_{k−j}
                          c_k = −(1/k) Σ_{j=1}^{k} j u_j s_{k−j}
    power (division)  v = u^α (α ∉ ℕ, e.g. −1, ½)
                          v_k = (1/(k u_0)) Σ_{j=0}^{k−1} (α(k−j) − j) u_{k−j} v_j

(integer powers become products, so u^n works where u_0 = 0).  The tape is scheduled in *waves*
— operations whose operands are ready — and each wave runs as a few vectorised NumPy operations
over all its nodes, so the cost per order is set by the depth of the expression graph, not its
size.

Step-size control from the last two coefficients (Jorba & Zou, 2005): with the state
y = (q, q̇), ε = atol + rtol·‖y_0‖∞ and the order K,

    h = exp(−0.7/(K − 1)) · min{ (ε/‖y_{K−1}‖∞)^{1/(K−1)}, (ε/‖y_K‖∞)^{1/K} },

or a fixed step.  The new state is the Taylor polynomial at τ = h (Horner); output between steps
is the same polynomial (dense output for free).

The plant's tape is built from the straight-line program of H, h, G and F (one program, common
subexpressions eliminated across them), so it has as many series products as the program has
products of varying quantities.  The same tape is printed as C and compiled
(:mod:`anadyn.numeric.taylor_c`, :mod:`anadyn.codegen.c_taylor`): with a C compiler
:class:`TaylorIntegrator` runs the whole step loop — the recurrences, the series solve, the
step size, Horner, the dense output — in one C call; this module's NumPy tape is the fallback
without a compiler (``backend="numpy"``) and the independent check of the C in the tests.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np
import symengine as se

from anadyn.errors import InputError

__all__ = ["Tape", "TapeBuilder", "Compiler", "TaylorSystem", "TaylorIntegrator", "TaylorResult"]


# ----------------------------------------------------------------------------------------------
# the tape
# ----------------------------------------------------------------------------------------------
IN, CONST, SOP, SIN, COS, POW = "in", "const", "sop", "sin", "cos", "pow"


class TapeBuilder:
    """Builds a DAG of series operations; nodes are ints, constants stay Python floats.

    Node kinds: ``in`` (coefficients written from outside), ``const``, ``sop`` (c₀ + Σ c a b),
    ``sin``/``cos`` (always made as a pair), ``pow`` (u^α).  Identical operations are shared.
    """

    def __init__(self):
        self.nodes: list[tuple] = []
        self._memo: dict = {}
        self.ONE = self.const(1.0)
        self.ZERO = self.const(0.0)

    def _add(self, key) -> int:
        i = self._memo.get(key)
        if i is None:
            i = len(self.nodes)
            self.nodes.append(key)
            self._memo[key] = i
        return i

    def input(self, label: str) -> int:
        """A node whose coefficients are written from outside (``label``: q_j, q̇_j, …)."""
        return self._add((IN, label))

    def const(self, value: float) -> int:
        """A constant node (shared by value)."""
        return self._add((CONST, float(value)))

    def node(self, x) -> int:
        """``x`` as a node (a float becomes a constant node)."""
        return self.const(x) if isinstance(x, float) else x

    def sop(self, c0: float, terms) -> float | int:
        """c₀ + Σ c·a·b over (c, a, b) with a, b nodes or floats; a float if nothing varies."""
        acc: dict = {}
        for c, a, b in terms:
            if not isinstance(a, float) and self.nodes[a][0] == CONST:
                a = self.nodes[a][1]
            if not isinstance(b, float) and self.nodes[b][0] == CONST:
                b = self.nodes[b][1]
            if isinstance(a, float):
                a, b = b, a
            if isinstance(b, float):
                c, b = c * b, self.ONE
            if isinstance(a, float):        # both constant
                c0 += c * a
                continue
            if c == 0.0:
                continue
            key = (a, b) if a <= b or b == self.ONE else (b, a)
            if key[0] == self.ONE:
                key = (key[1], key[0])
            acc[key] = acc.get(key, 0.0) + c
        acc = {k: v for k, v in acc.items() if v != 0.0}
        if not acc:
            return float(c0)
        if c0 == 0.0 and len(acc) == 1:
            (a, b), c = next(iter(acc.items()))
            if c == 1.0 and b == self.ONE:
                return a
        return self._add((SOP, float(c0), tuple(sorted((a, b, c) for (a, b), c in acc.items()))))

    def mul(self, a, b):
        """The product a·b as a sum-of-products node (w_k = Σ_j a_j b_{k−j})."""
        return self.sop(0.0, [(1.0, a, b)])

    def sincos(self, u) -> tuple:
        """(sin u, cos u) as a pair of nodes (s_k = (1/k) Σ j u_j c_{k−j}, c_k = −(1/k) Σ j u_j
        s_{k−j}), or two floats for a constant u."""
        if isinstance(u, float):
            return math.sin(u), math.cos(u)
        s = self._add((SIN, u))
        c = self._add((COS, u))
        return s, c

    def pow(self, u, alpha: float):
        """u^α: u itself for α = 1, 1 for α = 0, a product for a positive integer α, otherwise a
        power node (v_k = (1/(k u_0)) Σ_{j<k} (α(k−j) − j) u_{k−j} v_j); a float for a
        constant u."""
        if isinstance(u, float):
            return u ** alpha
        if alpha == 1.0:
            return u
        if alpha == 0.0:
            return 1.0
        if alpha == int(alpha) and alpha > 0:
            return self.product([u] * int(alpha))
        return self._add((POW, u, float(alpha)))

    def product(self, factors: Sequence) -> float | int:
        """Π factors, as a balanced tree of binary products (shared where equal)."""
        c, fs = 1.0, []
        for f in factors:
            if isinstance(f, float):
                c *= f
            else:
                fs.append(f)
        if not fs:
            return c
        while len(fs) > 2:
            fs = sorted(fs)
            nxt = [self.mul(fs[i], fs[i + 1]) for i in range(0, len(fs) - 1, 2)]
            if len(fs) % 2:
                nxt.append(fs[-1])
            fs = nxt
        if len(fs) == 1:
            return fs[0] if c == 1.0 else self.sop(0.0, [(c, fs[0], self.ONE)])
        return self.sop(0.0, [(c, fs[0], fs[1])])

    def build(self) -> "Tape":
        """The finished :class:`Tape` of the nodes built so far."""
        return Tape(self.nodes, self.ONE, self.ZERO)


class Tape:
    """A scheduled tape: ``run(T, k)`` fills coefficient k of every computed node in ``T``.

    ``T`` has shape (number of nodes, K + 1); the inputs' coefficients 0..k must be in place.
    """

    def __init__(self, nodes: list[tuple], one: int, zero: int):
        self.nodes = nodes
        self.n = n = len(nodes)
        self.ONE, self.ZERO = one, zero
        wave = [0] * n
        for i, nd in enumerate(nodes):
            kind = nd[0]
            if kind == SOP:
                wave[i] = 1 + max(max(wave[a], wave[b]) for a, b, _ in nd[2])
            elif kind in (SIN, COS, POW):
                wave[i] = 1 + wave[nd[1]]
        self.depth = max(wave) if n else 0
        self.inputs = [i for i, nd in enumerate(nodes) if nd[0] == IN]
        self.consts = [(i, nd[1]) for i, nd in enumerate(nodes) if nd[0] == CONST]
        counts = {k: 0 for k in (SOP, SIN, POW)}
        groups = []
        for w in range(1, self.depth + 1):
            ids = [i for i in range(n) if wave[i] == w]
            sop = [i for i in ids if nodes[i][0] == SOP]
            sin = [i for i in ids if nodes[i][0] == SIN]
            pw = [i for i in ids if nodes[i][0] == POW]
            if sop:
                A, B, C, S = [], [], [], []
                for s, i in enumerate(sop):
                    for a, b, c in nodes[i][2]:
                        A.append(a)
                        B.append(b)
                        C.append(c)
                        S.append(s)
                groups.append((SOP, np.array(sop), np.array([nodes[i][1] for i in sop]),
                               np.array(A), np.array(B), np.array(C), np.array(S), len(sop)))
                counts[SOP] += len(A)
            if sin:
                U = [nodes[i][1] for i in sin]
                cos = [self._cos_of(i) for i in sin]
                groups.append((SIN, np.array(sin), np.array(cos), np.array(U)))
                counts[SIN] += len(sin)
            if pw:
                groups.append((POW, np.array(pw), np.array([nodes[i][1] for i in pw]),
                               np.array([nodes[i][2] for i in pw])[:, None]))
                counts[POW] += len(pw)
        self.groups = groups
        self.counts = counts          # product terms, sine/cosine pairs, powers
        self._linear_setup()

    def _cos_of(self, s: int) -> int:
        if not hasattr(self, "_cos_index"):
            self._cos_index = {nd[1]: i for i, nd in enumerate(self.nodes) if nd[0] == COS}
        return self._cos_index[self.nodes[s][1]]

    def new_table(self, K: int) -> np.ndarray:
        """A coefficient table for orders 0..K with the constants in place."""
        T = np.zeros((self.n, K + 1))
        for i, v in self.consts:
            T[i, 0] = v
        return T

    def run(self, T: np.ndarray, k: int) -> None:
        """Coefficient k of every node: order 0 by the waves, orders ≥ 1 by one linear solve."""
        if k == 0:
            self.run_waves(T, 0)
            self._factor(T)
        else:
            self._run_linear(T, k)

    def run_waves(self, T: np.ndarray, k: int) -> None:
        """Coefficient k by the recurrences, wave by wave (each wave vectorised)."""
        for g in self.groups:
            kind = g[0]
            if kind == SOP:
                _, out, c0, A, B, C, S, m = g
                if k == 0:
                    val = T[A, 0] * T[B, 0] * C
                    T[out, 0] = np.bincount(S, val, minlength=m) + c0
                else:
                    val = np.einsum("ij,ij->i", T[A, :k + 1], T[B, k::-1]) * C
                    T[out, k] = np.bincount(S, val, minlength=m)
            elif kind == SIN:
                _, s, c, U = g
                if k == 0:
                    T[s, 0] = np.sin(T[U, 0])
                    T[c, 0] = np.cos(T[U, 0])
                else:
                    ju = T[U, 1:k + 1] * np.arange(1, k + 1)
                    sk = np.einsum("ij,ij->i", ju, T[c, k - 1::-1]) / k
                    T[c, k] = -np.einsum("ij,ij->i", ju, T[s, k - 1::-1]) / k
                    T[s, k] = sk
            else:
                _, v, U, alpha = g
                if k == 0:
                    T[v, 0] = T[U, 0] ** alpha[:, 0]
                else:
                    j = np.arange(k)
                    w = alpha * (k - j) - j
                    T[v, k] = (w * T[U, k:0:-1] * T[v, :k]).sum(axis=1) / (k * T[U, 0])

    # -- orders ≥ 1 as one sparse triangular solve ----------------------------------------------
    # Every recurrence is linear in the newest coefficients of the operands:
    #   w_k = Σ c (a_0 b_k + a_k b_0) + Σ c Σ_{j=1}^{k−1} a_j b_{k−j}
    #   s_k = c_0 u_k + (1/k) Σ_{j=1}^{k−1} j u_j c_{k−j},   c_k = −s_0 u_k − (1/k) Σ … s_{k−j}
    #   v_k = (α v_0/u_0) u_k + (1/(k u_0)) Σ_{j=1}^{k−1} (α(k−j) − j) u_{k−j} v_j
    # so the order-k coefficients x_k of all nodes solve (I − J) x_k = e_k, with J the Jacobian of
    # the tape at the order-0 values (strictly lower triangular: the tape is topologically
    # ordered) and e_k the lower-order sums plus the inputs' coefficients.  J is the same for
    # every order of a step: it is factored once (sparse LU, no fill) after order 0.
    def _linear_setup(self):
        import scipy.sparse.linalg  # noqa: F401  (imported here, not inside the first step)

        nodes, n = self.nodes, self.n
        const = np.array([nd[0] == CONST for nd in nodes], dtype=bool)
        tA, tB, tC, tO = [], [], [], []
        sS, sC, sU, pV, pU, pA = [], [], [], [], [], []
        for i, nd in enumerate(nodes):
            if nd[0] == SOP:
                for a, b, c in nd[2]:
                    tA.append(a)
                    tB.append(b)
                    tC.append(c)
                    tO.append(i)
            elif nd[0] == SIN:
                sS.append(i)
                sC.append(self._cos_of(i))
                sU.append(nd[1])
            elif nd[0] == POW:
                pV.append(i)
                pU.append(nd[1])
                pA.append(nd[2])
        ar = lambda x, dt=np.int64: np.array(x, dtype=dt)   # noqa: E731
        self._t = (ar(tA), ar(tB), ar(tC, float), ar(tO))
        bil = self._t[1] != self.ONE          # linear terms (b = 1) have no lower-order sum
        self._tb = tuple(x[bil] for x in self._t)
        self._s = (ar(sS), ar(sC), ar(sU))
        self._p = (ar(pV), ar(pU), ar(pA, float))
        tA, tB, _, tO = self._t
        rows = np.concatenate([tO, tO, self._s[0], self._s[1], self._p[0]])
        cols = np.concatenate([tA, tB, self._s[2], self._s[2], self._p[1]])
        keep = ~const[cols]
        self._jkeep = keep
        rows = np.concatenate([rows[keep], np.arange(n)])
        cols = np.concatenate([cols[keep], np.arange(n)])
        key = cols * n + rows
        uniq, inv = np.unique(key, return_inverse=True)
        self._jinv = inv
        self._jnu = len(uniq)
        self._jindices = (uniq % n).astype(np.int32)
        self._jindptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)
        self._ones = np.ones(n)
        # a mirror of the coefficients the lower-order sums read, one row per order (contiguous)
        tb = self._tb
        parts = [("a", tb[0]), ("b", tb[1]), ("su", self._s[2]), ("sc", self._s[1]),
                 ("ss", self._s[0]), ("pu", self._p[1]), ("pv", self._p[0])]
        self._mcols, off = {}, 0
        for name, idx in parts:
            self._mcols[name] = slice(off, off + len(idx))
            off += len(idx)
        self._mix = np.concatenate([idx for _, idx in parts]).astype(np.int64)
        self._mirror = np.empty((0, len(self._mix)))

    def _factor(self, T: np.ndarray) -> None:
        from scipy.sparse import csc_matrix
        from scipy.sparse.linalg import splu

        tA, tB, tC, _ = self._t
        sS, sC, _ = self._s
        pV, pU, pA = self._p
        T0 = T[:, 0]
        jd = np.concatenate([tC * T0[tB], tC * T0[tA], T0[sC], -T0[sS],
                             pA * T0[pV] / T0[pU] if len(pV) else np.zeros(0)])
        vals = np.concatenate([-jd[self._jkeep], self._ones])
        data = np.bincount(self._jinv, vals, minlength=self._jnu)
        A = csc_matrix((data, self._jindices, self._jindptr), shape=(self.n, self.n))
        self._lu = splu(A, permc_spec="NATURAL", diag_pivot_thresh=0.0)
        if self._mirror.shape[0] != T.shape[1]:
            self._mirror = np.empty((T.shape[1], len(self._mix)))
        self._mirror[0] = T0[self._mix]

    def _run_linear(self, T: np.ndarray, k: int) -> None:
        n = self.n
        e = np.zeros(n)
        M = self._mirror
        if k >= 2:
            _, _, tC, tO = self._tb
            a, b = self._mcols["a"], self._mcols["b"]
            val = np.einsum("ji,ji->i", M[1:k, a], M[k - 1:0:-1, b]) * tC
            e += np.bincount(tO, val, minlength=n)
            sS, sC, _ = self._s
            if len(sS):
                ju = M[1:k, self._mcols["su"]] * np.arange(1, k)[:, None]
                e[sS] = np.einsum("ji,ji->i", ju, M[k - 1:0:-1, self._mcols["sc"]]) / k
                e[sC] = -np.einsum("ji,ji->i", ju, M[k - 1:0:-1, self._mcols["ss"]]) / k
            pV, _, pA = self._p
            if len(pV):
                j = np.arange(1, k)[:, None]
                w = pA * (k - j) - j
                pu = M[:, self._mcols["pu"]]
                e[pV] = (w * pu[k - 1:0:-1] * M[1:k, self._mcols["pv"]]).sum(axis=0) / (k * pu[0])
        inp = self.inputs
        e[inp] = T[inp, k]
        x = self._lu.solve(e)
        T[:, k] = x
        M[k] = x[self._mix]

    def series(self, inputs: Mapping[int, Sequence[float]], outputs: Sequence[int], K: int):
        """Taylor coefficients 0..K of ``outputs`` for given input series (dict node → coeffs)."""
        T = self.new_table(K)
        for i, c in inputs.items():
            c = np.asarray(c, dtype=float)
            T[i, :len(c)] = c[:K + 1]
        for k in range(K + 1):
            self.run(T, k)
        return T[list(outputs)]


class Compiler:
    """Compiles SymEngine expressions over a derivation's definitions into tape nodes.

    ``symbols`` maps the varying symbols (q, q̇, inputs) to input nodes; every other free symbol
    is a definition (compiled once, shared) or a parameter (its value from ``values``).  Several
    compilers — e.g. the plant and a controller with other parameter values — can share one
    builder; equal operations are then shared between them.
    """

    def __init__(self, builder: TapeBuilder, defs, symbols: Mapping, values: Mapping[str, float]):
        self.b = builder
        self.defs = defs
        self.symbols = dict(symbols)
        self.values = {str(k): float(v) for k, v in values.items()}
        self._memo: dict = {}

    def __call__(self, expr):
        e = se.sympify(expr)
        r = self._memo.get(e)
        if r is None:
            r = self._compile(e)
            self._memo[e] = r
        return r

    def _symbol(self, s):
        if s in self.symbols:
            return self.symbols[s]
        d = self.defs.get(s) if self.defs is not None else None
        if d is not None:
            return self(d.expr)
        name = str(s)
        if name in self.values:
            return self.values[name]
        raise InputError(f"Taylor tape: no value for the symbol '{name}'")

    def _factors(self, e, out: list) -> float:
        """Append the varying factors of a product to ``out``; return its constant factor."""
        c = 1.0
        args = e.args if e.is_Mul else (e,)
        for a in args:
            if a.is_Number:
                c *= float(a)
            elif a.is_Pow and a.args[1].is_Integer and int(a.args[1]) > 1:
                x = self(a.args[0])
                n = int(a.args[1])
                if isinstance(x, float):
                    c *= x ** n
                else:
                    out.extend([x] * n)
            else:
                x = self(a)
                if isinstance(x, float):
                    c *= x
                else:
                    out.append(x)
        return c

    def _term(self, e):
        fs: list = []
        c = self._factors(e, fs)
        if not fs:
            return c, None, None
        if len(fs) == 1:
            return c, fs[0], self.b.ONE
        if len(fs) == 2:
            return c, fs[0], fs[1]
        fs = sorted(fs)
        head = self.b.product(fs[:-1])
        return c, head, fs[-1]

    def _compile(self, e):
        b = self.b
        if e.is_Number:
            return float(e)
        if e == se.pi:
            return math.pi
        if e.is_Symbol:
            return self._symbol(e)
        if e.is_Add or e.is_Mul:
            c0, terms = 0.0, []
            for a in (e.args if e.is_Add else (e,)):
                c, x, y = self._term(a)
                if x is None:
                    c0 += c
                else:
                    terms.append((c, x, y))
            return b.sop(c0, terms)
        if e.is_Pow:
            base, ex = e.args
            if not ex.is_Number:
                raise InputError(f"Taylor tape: a power with a varying exponent: {e}")
            alpha = float(ex)
            if ex.is_Integer and int(ex) > 1:
                return b.product([self(base)] * int(ex))
            return b.pow(self(base), alpha)
        if e.is_Function:
            name = type(e).__name__.lower()
            if name in ("sin", "cos") and len(e.args) == 1:
                s, c = b.sincos(self(e.args[0]))
                return s if name == "sin" else c
            if name == "sqrt":
                return b.pow(self(e.args[0]), 0.5)
            raise InputError(f"Taylor tape: no series recurrence for the function {name}()")
        raise InputError(f"Taylor tape: cannot compile {e}")


# ----------------------------------------------------------------------------------------------
# the mechanical system on a tape
# ----------------------------------------------------------------------------------------------
class TaylorSystem:
    """H(q) q̈ = r, r = Q − h(q, q̇) − G(q) − F(q̇), compiled into one tape (H with the armature;
    F viscous only: Coulomb friction is not smooth and is refused).

    The plant's tape is the straight-line program of H (from the composite subsystems, the
    armature on its diagonal), h (form 2, through the quasi-velocities), G and F — the
    quantities the forward dynamics ``fd`` solves with — built by
    :func:`anadyn.symbolic.program.build` (common subexpressions eliminated over all of them
    at once), each assignment lifted to truncated power series: the tape is as small as the
    program.

    ``Q``: None (free motion), a constant vector, or a control law with
    ``law.tape_expressions(dyn)`` → (expressions of Q_j, {symbol: name} of its exogenous inputs,
    controller parameter values) and ``law.exogenous(t0, K)`` → {name: (K+1,) coefficients}
    (the Taylor coefficients of the programmed motion at t₀); see
    :class:`anadyn.numeric.control.Timofeev`.
    """

    def __init__(self, dyn, values: Mapping[str, float] | None = None, Q=None):
        from anadyn.dynamics.functions import Function
        from anadyn.symbolic.program import build

        self.dyn = dyn
        self.N = N = dyn.N
        self.values = dyn.model.parameter_values(values)
        if any(se.sympify(c) != 0 for b_ in dyn.model.bodies for c in b_.joint.coulomb):
            raise InputError("the Taylor method needs smooth equations and Coulomb friction "
                             "(sign dq) is not: use the integrator dop853 or rk45")
        b = TapeBuilder()
        self.q_in = [b.input(str(s)) for s in dyn.q]
        self.dq_in = [b.input(str(s)) for s in dyn.dq]
        upper = [(i, j) for i in range(N) for j in range(i, N)]
        # viscous friction F_j = F_v,j q̇_j is smooth: r = Q − h − G − F
        fric = [j for j in range(N) if dyn.F[j] != 0]
        outs = ([dyn.H_composite[i][j] for i, j in upper] + list(dyn.h_quasi)
                + list(dyn.moments.G[1:]) + [dyn.F[j] for j in fric])
        prog = build(dyn, Function("taylor", ("q", "dq"), tuple(outs), (len(outs),),
                                   "H (upper triangle), h, G and F, for the Taylor tape."))
        plant = Compiler(b, None, {**dict(zip(dyn.q, self.q_in)),
                                   **dict(zip(dyn.dq, self.dq_in))}, self.values)
        for sym, e in prog.assignments:
            plant.symbols[sym] = plant(e)
        o = [plant(e) for e in prog.outputs]
        H = [[None] * N for _ in range(N)]
        for (i, j), x in zip(upper, o):
            H[i][j] = H[j][i] = b.node(x)
        m = len(upper)
        h, G = o[m:m + N], o[m + N:m + 2 * N]
        F = [None] * N
        for j, x in zip(fric, o[m + 2 * N:]):
            F[j] = x
        self.law = None
        self.exo: dict[str, int] = {}
        if Q is None or not hasattr(Q, "tape_expressions"):
            Qv = np.zeros(N) if Q is None else np.broadcast_to(np.asarray(Q, float), (N,))
            Qn = [float(x) for x in Qv]
        else:
            self.law = Q
            exprs, exo_syms, cvals = Q.tape_expressions(dyn)
            syms = {**dict(zip(dyn.q, self.q_in)), **dict(zip(dyn.dq, self.dq_in))}
            for s, name in exo_syms.items():
                self.exo[name] = b.input(name)
                syms[s] = self.exo[name]
            ctrl = Compiler(b, dyn.defs, syms, cvals)
            Qn = [ctrl(e) for e in exprs]
        self.r = [b.node(b.sop(0.0, [(1.0, Qn[j], b.ONE), (-1.0, h[j], b.ONE),
                                      (-1.0, G[j], b.ONE)]
                               + ([(-1.0, F[j], b.ONE)] if F[j] is not None else [])))
                  for j in range(N)]
        self.H_idx = np.array(H)
        self.tape = b.build()

    def describe(self) -> str:
        """One line on the tape: nodes, depth in waves, product terms, sine/cosine pairs and
        powers."""
        c = self.tape.counts
        return (f"{self.tape.n} nodes, depth {self.tape.depth} waves, {c[SOP]} product terms, "
                f"{c[SIN]} sine/cosine pairs, {c[POW]} powers")


@dataclass
class TaylorResult:
    """Output of :meth:`TaylorIntegrator.integrate`: states at ``t`` and the cost."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    steps: int
    step_sizes: list = field(default_factory=list)
    wall: float = 0.0
    order: int = 0

    @property
    def passes(self) -> int:
        """Tape passes (one per order per step): the Taylor analogue of function evaluations."""
        return self.steps * self.order


class TaylorIntegrator:
    """The Taylor-series method of order ``order`` on a :class:`TaylorSystem` (module docstring).

    ``step``: a fixed step (None: the step-size control from the last two coefficients, with
    ``rtol``, ``atol``); ``max_step`` caps the controlled step.

    ``backend``: ``"c"`` — the tape printed as C and compiled (:mod:`anadyn.numeric.taylor_c`):
    :meth:`integrate` runs the whole step loop in one C call (with a control law, whose
    programmed motion enters by Taylor coefficients computed in Python, one C call per step);
    ``"numpy"`` — the NumPy tape of this module; ``"auto"`` (default): C when a C compiler
    (``$CC`` or ``cc``) is there, else NumPy.  :attr:`backend` says which one runs; ``cache``
    is where the compiled C is kept (as for :func:`anadyn.compile`).
    """

    def __init__(self, system: TaylorSystem, order: int = 20, rtol: float = 1e-12,
                 atol: float = 1e-12, step: float | None = None, max_step: float = math.inf,
                 backend: str = "auto", cache=True):
        if not isinstance(order, (int, np.integer)) or order < 2:
            raise InputError(f"Taylor integrator: the order must be an integer ≥ 2, got {order}")
        if step is not None and not step > 0:
            raise InputError(f"Taylor integrator: the step must be positive, got {step}")
        if not (rtol >= 0 and atol >= 0 and rtol + atol > 0):
            raise InputError("Taylor integrator: rtol and atol must be ≥ 0, not both zero")
        self.sys = system
        self.K = int(order)
        self.rtol, self.atol = float(rtol), float(atol)
        self.step = step
        self.max_step = max_step
        if backend not in ("auto", "c", "numpy"):
            raise InputError(f"Taylor integrator: backend must be auto, c or numpy, not "
                             f"'{backend}'")
        self._c = None
        if backend != "numpy":
            from anadyn.numeric.taylor_c import compiled_tape

            try:
                self._c = compiled_tape(system, cache=cache)
            except RuntimeError as e:          # a compiler that fails: NumPy, unless asked for C
                if backend == "c":
                    raise
                import warnings

                warnings.warn(f"Taylor integrator: {e}; using the NumPy tape", RuntimeWarning,
                              stacklevel=2)
            if self._c is None and backend == "c":
                raise InputError("Taylor integrator: the backend c needs a C compiler ($CC or "
                                 "cc)")
        self.backend = "numpy" if self._c is None else "c"
        self.T = system.tape.new_table(self.K)
        self._safety = math.exp(-0.7 / (self.K - 1))

    def coefficients(self, t: float, q, dq) -> np.ndarray:
        """Taylor coefficients (K+1, 2N) of y = (q, q̇) at t (row k: y_k):

            q_{k+1} = q̇_k / (k + 1),  q̇_{k+1} = q̈_k / (k + 1),
            q̈_k = H_0⁻¹ (r_k − Σ_{j=1}^{k} H_j q̈_{k−j}),   r = Q − h − G,

        with H_0 factored numerically here, once per step (Cholesky, H_0⁻¹ = L⁻ᵀ L⁻¹); a
        failed factorisation (H_0 not positive definite) raises InputError.  Afterwards
        :attr:`T` holds the node coefficients (orders 0..K−1) of either backend.
        """
        s, T, K, N = self.sys, self.T, self.K, self.sys.N
        exo = s.law.exogenous(t, K) if s.law is not None else {}
        if self._c is not None:
            Y, self.T = self._c.coefficients(q, dq, K, exo, t)
            return Y
        for name, coeffs in exo.items():
            T[s.exo[name]] = coeffs
        Y = np.empty((K + 1, 2 * N))
        Y[0, :N], Y[0, N:] = q, dq
        dd = np.empty((K, N))
        Hs = np.empty((K, N, N))
        qi, dqi, Hi, ri = s.q_in, s.dq_in, s.H_idx, s.r
        tape = s.tape
        Hinv = None
        for k in range(K):
            T[qi, k] = Y[k, :N]
            T[dqi, k] = Y[k, N:]
            tape.run(T, k)
            Hs[k] = T[Hi, k]
            rhs = T[ri, k]
            if k == 0:
                try:
                    L = np.linalg.cholesky(Hs[0])
                except np.linalg.LinAlgError:
                    raise InputError(f"the inertia matrix is not positive definite at t = {t:g} "
                                     "(check the parameter values)") from None
                Li = np.linalg.inv(L)
                Hinv = Li.T @ Li
            else:
                rhs = rhs - np.einsum("jab,jb->a", Hs[1:k + 1], dd[k - 1::-1])
            dd[k] = Hinv @ rhs
            Y[k + 1, :N] = Y[k, N:] / (k + 1)
            Y[k + 1, N:] = dd[k] / (k + 1)
        return Y

    def step_size(self, Y: np.ndarray) -> float:
        """The step h from the Taylor coefficients ``Y`` of the state (module docstring): the
        fixed step, or exp(−0.7/(K−1))·min_{j∈{K−1,K}} (ε/‖y_j‖∞)^{1/j} with ε = atol +
        rtol‖y_0‖∞, capped at ``max_step``."""
        if self.step is not None:
            return self.step
        K = self.K
        eps = self.atol + self.rtol * np.abs(Y[0]).max()
        rho = math.inf
        for j in (K - 1, K):
            nj = np.abs(Y[j]).max()
            if nj > 0:
                rho = min(rho, (eps / nj) ** (1.0 / j))
        return min(self._safety * rho, self.max_step)

    @staticmethod
    def horner(Y: np.ndarray, tau) -> np.ndarray:
        """Σ_k Y_k τ^k for scalar or 1-D τ (rows: one per τ)."""
        tau = np.asarray(tau, dtype=float)
        out = np.broadcast_to(Y[-1], tau.shape + Y.shape[1:]).copy()
        for k in range(Y.shape[0] - 2, -1, -1):
            out = out * tau[..., None] + Y[k]
        return out

    def integrate(self, t0: float, t1: float, q0, dq0, t_eval=None,
                  progress: Callable[[float], None] | None = None,
                  max_steps: int = 10_000_000) -> TaylorResult:
        """Integrate from t0 to t1 > t0; states at ``t_eval`` (default: the step ends).

        ``wall`` of the result: the seconds spent in the step loop (with the C backend and no
        control law: the C calls), not building or compiling the tape."""
        N = self.sys.N
        if self._c is not None and not self.sys.exo:
            start = time.perf_counter()
            ts, Ya, sizes = self._c.integrate(
                t0, t1, np.concatenate([np.asarray(q0, float), np.asarray(dq0, float)]), self.K,
                self.rtol, self.atol, self.step, self.max_step, t_eval, progress, max_steps)
            return TaylorResult(ts, Ya[:, :N], Ya[:, N:], len(sizes), sizes,
                                time.perf_counter() - start, self.K)
        y = np.concatenate([np.asarray(q0, float), np.asarray(dq0, float)])
        t = float(t0)
        te = None if t_eval is None else np.asarray(t_eval, dtype=float)
        ts, ys = ([t], [y.copy()]) if te is None else ([], [])
        pos = 0
        if te is not None:
            while pos < len(te) and te[pos] <= t:
                if te[pos] == t:
                    ts.append(t)
                    ys.append(y.copy())
                pos += 1
        sizes = []
        start = time.perf_counter()
        steps = 0
        while t < t1:
            if steps >= max_steps:
                raise InputError(f"Taylor integrator: more than {max_steps} steps")
            Y = self.coefficients(t, y[:N], y[N:])
            h = self.step_size(Y)
            if math.isnan(h) or h <= 0:
                raise InputError(f"Taylor integrator: step size {h} at t = {t:g}")
            if t + h >= t1 or (t1 - (t + h)) < 1e-12 * max(1.0, abs(t1)):
                h = t1 - t
            tn = t + h
            if te is not None:
                stop = pos
                while stop < len(te) and te[stop] <= tn:
                    stop += 1
                if stop > pos:
                    ts.extend(te[pos:stop])
                    ys.extend(self.horner(Y, te[pos:stop] - t))
                    pos = stop
            y = self.horner(Y, h)
            if not np.all(np.isfinite(y)):
                raise InputError(f"Taylor integrator: the solution blew up at t = {tn:g}")
            t = tn
            steps += 1
            sizes.append(h)
            if te is None:
                ts.append(t)
                ys.append(y.copy())
            if progress is not None:
                progress(t)
        Ya = np.array(ys).reshape(-1, 2 * N)
        return TaylorResult(np.array(ts), Ya[:, :N], Ya[:, N:], steps, sizes,
                            time.perf_counter() - start, self.K)
