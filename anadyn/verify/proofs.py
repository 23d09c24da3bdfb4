"""Symbolic proofs of the identities a derivation must satisfy.

Every proof writes both sides out in parameters, prismatic coordinates, velocities,
accelerations and s_i, c_i (all other definitions substituted), and compares their normal forms
modulo s_i² + c_i² = 1 (:func:`anadyn.symbolic.trig.normal_form`, canonical), so a passed proof
is an identity on every configuration, not a sample.  A proof whose written-out form would be
too large is reported as skipped (the numeric checks of :mod:`anadyn.verify.checks` still run).

* symmetry:    H_jk (row j of the recursion) ≡ H_kj (row k)                  for j < k
* gyroscopic:  Σ_j g_j q̇_j ≡ 0
* Christoffel: ∂H_jk/∂q_l ≡ Γ_jkl + Γ_kjl  (so Ḣ − 2C is skew-symmetric)
* forms:       Q(form 1) ≡ H q̈ + h + G,  h(form 2) ≡ h(form 3)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import symengine as se

from anadyn.symbolic.polynomial import cubic, quadratic
from anadyn.symbolic.trig import normal_form


@dataclass
class Proof:
    """The outcome of one symbolic proof: ``status`` proved, failed or skipped (written-out form
    too large), the number of identities compared and the labels of those that differ."""

    name: str
    status: str = "proved"          # proved | failed | skipped
    detail: str = ""
    items: int = 0
    failures: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Whether the proof did not fail (proved, or skipped as too large)."""
        return self.status != "failed"


class Prover:
    """Proves the identities of the module docstring for one derivation, writing expressions out
    of ``defs`` (default the derivation's; an extras layer for its child definitions) in s_i,
    c_i and comparing normal forms; a proof larger than ``max_terms`` terms is skipped."""

    def __init__(self, dyn, max_terms: int = 20000, defs=None):
        self.dyn = dyn
        # the layer of definitions expressions are written out from (extras: their child layer)
        self.defs = defs if defs is not None else dyn.defs
        self.pairs = dyn.frames.pairs
        self.trig = [s for p in self.pairs for s in p]
        self.max_terms = max_terms
        self._memo: dict = {}

    def written(self, e):
        """``e`` with every definition but s_i, c_i substituted."""
        d = self.defs
        e = se.sympify(e)
        sub = {}
        for s in e.free_symbols:
            if s in self.trig or not d.is_defined(s):
                continue
            if s not in self._memo:
                self._memo[s] = self.written(d.get(s).expr)
            sub[s] = self._memo[s]
        return e.xreplace(sub) if sub else e

    def zero(self, e) -> bool:
        """Whether ``e`` vanishes identically.  A model that carries floating-point numbers (a
        URDF with rotations that are not multiples of 90°) leaves rounding residues: those count
        as zero when every coefficient left is below 1e-9 of the largest one compared."""
        w = self.written(e)
        ex = se.expand(w)
        if ex.is_Add and len(ex.args) > self.max_terms:
            raise _TooLarge
        nf = normal_form(ex, self.pairs)
        if nf == 0:
            return True
        left = [_coeff(t) for t in (nf.args if nf.is_Add else (nf,))]
        if None in left:
            return False
        # the size of what was compared: the coefficients of each side before they cancelled
        scale = 0.0
        for part in (w.args if w.is_Add else (w,)):
            px = se.expand(part)
            for t in (px.args if px.is_Add else (px,)):
                c = _coeff(t, exact_too=True)
                scale = max(scale, abs(c) if c is not None else 0.0)
        return max(abs(c) for c in left) <= 1e-9 * max(scale, self._model_scale)

    @property
    def _model_scale(self) -> float:
        """The largest coefficient of the written-out H: the size of this model's numbers."""
        if not hasattr(self, "_scale"):
            self._scale = 0.0
            for row in self.dyn.form2.H_upper:
                for x in row:
                    px = se.expand(self.written(x))
                    for t in (px.args if px.is_Add else (px,)):
                        c = _coeff(t, exact_too=True)
                        self._scale = max(self._scale, abs(c) if c is not None else 0.0)
        return self._scale

    def dq(self, e, l: int):
        """∂e/∂q_l with s_l, c_l as atoms (ds/dq = c, dc/dq = −s)."""
        dyn = self.dyn
        e = self.written(e)
        out = se.diff(e, dyn.q[l])
        for (s, c) in self.pairs:
            d = dyn.defs.get(s)           # the pair of joint l, known by its value sin(q_l)
            if d is not None and d.expr == se.sin(dyn.q[l]):
                out += se.diff(e, s) * c - se.diff(e, c) * s
        return out

    def _run(self, name, items):
        pr = Proof(name)
        try:
            for label, expr in items:
                pr.items += 1
                if not self.zero(expr):
                    pr.status = "failed"
                    pr.failures.append(label)
        except _TooLarge:
            pr.status, pr.detail = "skipped", "written-out form too large"
        if pr.failures:
            pr.detail = "differs: " + ", ".join(pr.failures[:6])
        return pr

    def symmetry(self) -> Proof:
        """H_jk from row j ≡ H_kj from row k of the channel recursion, for j < k."""
        f2, N = self.dyn.form2, self.dyn.N
        return self._run("H symmetric", ((f"H{j + 1}{k + 1}", f2.H_lower[j][k] - f2.H_upper[j][k])
                                         for j in range(N) for k in range(j + 1, N)))

    def printed_H(self) -> Proof:
        """The printed H_jk (the cheaper of rows j and k, written out) ≡ H_jk of the recursion
        (``H_upper``), for j ≤ k."""
        f2, N = self.dyn.form2, self.dyn.N
        return self._run("printed H = recursion H",
                         ((f"H{j + 1}{k + 1}", f2.H[j][k] - f2.H_upper[j][k])
                          for j in range(N) for k in range(j, N)))

    def gyroscopic_power(self) -> Proof:
        """Σ_j g_j q̇_j ≡ 0 for the gyroscopic forces g_j of form 3, as a cubic in q̇ (Tait's
        definition: they do no work)."""
        dyn = self.dyn
        # Σ_j g_j q̇_j = Σ_jkl S_jkl q̇_j q̇_k q̇_l
        S = {(j, k, l): x for j, gj in enumerate(dyn.form3.gyro) for (k, l), x in gj.items()}
        P = cubic(S, dyn.dq)
        return self._run("gyroscopic power zero", [("sum g_j dq_j", P)])

    def christoffel(self) -> Proof:
        """∂H_jk/∂q_l ≡ Γ_jkl + Γ_kjl for every j ≤ k and l (Γ the symmetric coefficients of h in
        form 3), which makes Ḣ − 2C skew-symmetric."""
        dyn, N = self.dyn, self.dyn.N
        f3 = dyn.form3
        items = ((f"dH{j + 1}{k + 1}/dq{l + 1}",
                  self.dq(dyn.form2.H[j][k], l) - f3.Gamma(j, k, l) - f3.Gamma(k, j, l))
                 for j in range(N) for k in range(j, N) for l in range(N))
        return self._run("Christoffel (Hdot - 2C skew)", items)

    def forms(self) -> Proof:
        """The three forms agree, for every j: Q_j(form 1) ≡ Σ_k H_jk q̈_k + h_j + G_j + F_j (F_j
        the friction, sign q̇_j an atom of both sides); h_j(form
        2, quasi-velocities) ≡ h_j(form 3) = Σ_{k≤l} c_jkl q̇_k q̇_l; and h_j(form 3) ≡ its
        power-carrying part + its gyroscopic part g_j."""
        dyn, N = self.dyn, self.dyn.N
        f3 = dyn.form3
        items = []
        for j in range(N):
            rhs = se.Add(*[dyn.H[j][k] * dyn.ddq[k] for k in range(N)]) + dyn.h[j] + dyn.G[j] \
                + dyn.F[j]
            items.append((f"Q{j + 1}", dyn.tau[j] - rhs))
            h3 = quadratic(f3.c[j], dyn.dq)
            items.append((f"h{j + 1}", dyn.h[j] - h3))
            split = quadratic(f3.power[j], dyn.dq) + quadratic(f3.gyro[j], dyn.dq)
            items.append((f"split h{j + 1}", h3 - split))
        return self._run("forms agree", items)

    def all(self) -> list[Proof]:
        """Every proof, in order: symmetry, printed H, gyroscopic power, Christoffel, forms."""
        return [self.symmetry(), self.printed_H(), self.gyroscopic_power(), self.christoffel(),
                self.forms()]


class _TooLarge(Exception):
    pass


def _coeff(t, exact_too: bool = False):
    """The numeric coefficient of a monomial as a float when it is a floating-point number
    (or always, with ``exact_too``); None for an exact coefficient (a genuine difference)."""
    nums = [f for f in (t.args if t.is_Mul else (t,)) if f.is_Number]
    if not nums:
        return 1.0 if exact_too else None
    if exact_too or any(type(f).__name__ == "RealDouble" for f in nums):
        return float(nums[0])
    return None
