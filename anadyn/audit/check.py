"""Checking each entry of an audit file against the derivation.

Each entry is written out in parameters, joint variables and s_j, c_j — the hand formula through
the meanings of its names (:mod:`anadyn.audit.formulas`), the derived entry through anadyn's
definitions (:meth:`anadyn.verify.proofs.Prover.written`) — and the two are compared

* symbolically: the normal form of ``derived − hand`` modulo s_j² + c_j² = 1
  (:func:`anadyn.symbolic.trig.normal_form`, canonical, so *equal* means equal on every
  configuration; skipped above :data:`MAX_TERMS` terms), and
* numerically: the largest |derived − hand| over random states and parameter values, relative
  to the largest |derived| or |hand| (:data:`TOL`).

An entry is right when it is symbolically equal, or differs only by floating-point residues that
are numerically below TOL.  A wrong entry gets ``derived − hand`` in closed form and a sentence
saying what the hand formula lacks or has in excess, both in the paper's notation
(:class:`anadyn.symbolic.display.Display`).  The gyroscopic forces g_j are judged as a set by
:mod:`anadyn.audit.gyro`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import symengine as se

from anadyn.audit import gyro
from anadyn.audit.file import Entry, load_audit
from anadyn.audit.formulas import Resolver
from anadyn.audit.notation import Notation
from anadyn.kinematics.frames import product_cosines
from anadyn.symbolic.display import Display, text_of
from anadyn.symbolic.polynomial import quadratic
from anadyn.symbolic.trig import normal_form
from anadyn.verify.proofs import Prover

TOL = 1e-9
MAX_TERMS = 20000


@dataclass
class Result:
    """The verdict on one entry."""

    entry: Entry
    status: str               # right | wrong
    symbolic: str             # equal | differs | skipped
    numeric_error: float
    hand: se.Basic            # written out
    derived: se.Basic         # written out
    diff: se.Basic            # derived − hand, displayed (0 when equal)
    message: str = ""
    corrected: se.Basic | None = None     # the derived entry, displayed
    details: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Whether the hand-written entry is right."""
        return self.status == "right"


@dataclass
class Report:
    """The verdicts on every entry of one audit file, and on its set of gyroscopic forces."""

    robot: str
    title: str
    file: str
    file_title: str
    results: list
    gyro: gyro.GyroCheck | None

    @property
    def ok(self) -> bool:
        """Whether every entry is right and so is the set of gyroscopic forces (if given)."""
        return all(r.ok for r in self.results) and (self.gyro is None or
                                                     self.gyro.status == "right")


class Auditor:
    """Compares hand entries with the entries of the derivation ``dyn``; ``seed`` and ``states``
    choose the random states of the numeric comparison."""

    tol = TOL

    def __init__(self, dyn, seed: int = 0, states: int = 12):
        self.dyn = dyn
        self.prover = Prover(dyn)
        self.nt = Notation(dyn)
        self.display = Display(self.nt.pairs, product_cosines(dyn.frames, dyn.defs), dyn.params,
                               (*dyn.dq, *dyn.ddq), self.nt.subsystem_names())
        self.seed, self.states = seed, states

    def derived(self, e: Entry) -> se.Basic:
        """anadyn's entry ``e`` written out: H_jk, h_j, G_j, Q_j, the Christoffel g_j
        (Σ_kl S_jkl q̇_k q̇_l of form 3) or the power Σ_j h_j q̇_j."""
        dyn, w = self.dyn, self.prover.written
        if e.kind == "H":
            return w(dyn.H[e.index[0]][e.index[1]])
        if e.kind == "h":
            return w(dyn.h[e.index[0]])
        if e.kind == "G":
            return w(dyn.G[e.index[0]])
        if e.kind == "Q":
            return w(dyn.tau[e.index[0]])
        if e.kind == "g":
            return w(quadratic(dyn.form3.gyro[e.index[0]], dyn.dq))
        return w(se.Add(*[dyn.h[j] * dyn.dq[j] for j in range(dyn.N)]))

    def nf(self, e) -> se.Basic | None:
        """The normal form of ``e`` modulo s_j² + c_j² = 1, or None when it is too large."""
        ex = se.expand(e)
        if ex.is_Add and len(ex.args) > MAX_TERMS:
            return None
        return normal_form(ex, self.nt.pairs)

    # numeric agreement at random states and parameter values
    @property
    def _numeric_args(self):
        if not hasattr(self, "_args"):
            dyn = self.dyn
            trig = [x for p in self.nt.pairs for x in p]
            self._args = [*dyn.params, *dyn.q, *dyn.dq, *dyn.ddq, *trig]
            rng = np.random.default_rng(self.seed)
            n, N = self.states, dyn.N
            P = rng.uniform(0.5, 1.5, (n, len(dyn.params)))
            q = rng.uniform(-math.pi, math.pi, (n, N))
            dq, ddq = rng.uniform(-2, 2, (n, N)), rng.uniform(-2, 2, (n, N))
            rot = [k - 1 for k in self.nt.trig]
            T = np.concatenate([np.stack([np.sin(q[:, k]), np.cos(q[:, k])], axis=1)
                                for k in rot], axis=1) if rot else np.zeros((n, 0))
            self._X = np.concatenate([P, q, dq, ddq, T], axis=1)
        return self._args, self._X

    def values(self, e) -> np.ndarray:
        """``e`` at the random states (parameters, q, q̇, q̈, and s_j, c_j consistent with q)."""
        args, X = self._numeric_args
        f = se.Lambdify(args, [se.sympify(e)], real=True)
        return np.array([float(f(x)[0]) for x in X])

    def numeric_error(self, a, b) -> float:
        """max |a − b| over the random states, relative to the largest |a| or |b|."""
        va, vb = self.values(a), self.values(b)
        scale = max(float(np.max(np.abs(va))), float(np.max(np.abs(vb))), 1e-300)
        return float(np.max(np.abs(va - vb))) / scale if np.any(va != vb) else 0.0

    def check(self, e: Entry, hand: se.Basic) -> Result:
        """The verdict on entry ``e`` with the written-out hand formula ``hand``."""
        der = self.derived(e)
        d = self.nf(der - hand)
        if d is None:
            symbolic = "skipped"
        else:
            symbolic = "equal" if d == 0 else "differs"
        err = self.numeric_error(der, hand)
        if symbolic == "equal":
            ok = True
        elif symbolic == "differs":
            ok = err <= TOL and _only_floats(d)
        else:
            ok = err <= TOL
        disp = self.display
        diff = se.Integer(0) if ok else disp(der - hand)
        r = Result(e, "right" if ok else "wrong", symbolic, err, hand, der, diff)
        if e.kind in ("H", "h", "G", "g"):
            r.corrected = disp(der)
        if not ok:
            r.message = self.describe(der, hand)
        if e.kind == "g":
            gyro.judge_entry(r, self.dyn)
        return r

    def describe(self, der, hand) -> str:
        """One sentence: what the hand formula lacks, has in excess, or has wrong."""
        nd = normal_form(se.expand(der), self.nt.pairs)
        nh = normal_form(se.expand(hand), self.nt.pairs)
        disp = self.display
        if nh == 0:
            return f"the hand formula is 0; the entry is {text_of(disp(der))}"
        if nd == 0:
            return f"the entry is 0; the hand formula has {text_of(disp(hand))}"
        if se.expand(nd + nh) == 0:
            return "the sign is wrong: the hand formula is −(the entry)"
        cd, ch = _coefficients(nd), _coefficients(nh)
        lacks = se.Add(*[c * m for m, c in cd.items() if m not in ch])
        extra = se.Add(*[c * m for m, c in ch.items() if m not in cd])
        other = se.Add(*[(cd[m] - ch[m]) * m for m in cd if m in ch and cd[m] != ch[m]])
        parts = []
        if lacks != 0:
            parts.append(f"lacks the term(s) {text_of(disp(lacks))}")
        if extra != 0:
            parts.append(f"has the extra term(s) {text_of(disp(extra))}")
        if other != 0:
            parts.append(f"differs in the coefficients by {text_of(disp(other))} "
                         "(derived − hand)")
        return "the hand formula " + "; ".join(parts)


def _coefficients(e) -> dict:
    """{monomial without its numeric factor: numeric factor} of an expanded polynomial."""
    out: dict = {}
    for t in (e.args if e.is_Add else (e,)):
        c, rest = se.Integer(1), []
        for f in (t.args if t.is_Mul else (t,)):
            if f.is_Number:
                c = c * f
            else:
                rest.append(f)
        m = se.Mul(*rest)
        out[m] = out.get(m, se.Integer(0)) + c
    return {m: c for m, c in out.items() if c != 0}


def _only_floats(e) -> bool:
    """Whether every term of ``e`` has a floating-point coefficient (a rounding residue)."""
    return all(any(type(f).__name__ == "RealDouble" for f in
                   (t.args if t.is_Mul else (t,))) for t in (e.args if e.is_Add else (e,)))


def audit(dyn, path, seed: int = 0) -> Report:
    """Check every entry of the audit file ``path`` against the derivation ``dyn``."""
    file = load_audit(path, dyn)
    a = Auditor(dyn, seed=seed)
    res = Resolver(a.nt, file, a.prover.written)
    hands = [res.formula(e.text, f"entry '{e.name}'", e) for e in file.entries]
    res.check_where()
    results = [a.check(e, h) for e, h in zip(file.entries, hands)]
    g = gyro.gyroscopic(a, results, res.refs)
    return Report(dyn.model.name, dyn.model.title, str(path), file.title, results, g)
