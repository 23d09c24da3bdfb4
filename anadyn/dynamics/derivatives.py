"""Derivatives of the equations of motion in closed form, from the straight-line programs.

Inverse dynamics τ(q, q̇, q̈) = H(q) q̈ + h(q, q̇) + G(q) + F(q̇):

    ∂τ/∂q, ∂τ/∂q̇        the chain rule through the program of τ (form 1, every named quantity
                          of the recursion differentiated once), the Jacobian accumulated in the
                          cheapest of forward, reverse and cross-country orders (vertex
                          elimination: :mod:`anadyn.symbolic.tangent`);  ∂τ/∂q̈ = H.  The
                          derivation compares this program with the adjoint of the recursion
                          (:mod:`anadyn.dynamics.recursive_derivatives`) and keeps the cheaper.

Forward dynamics q̈ = H⁻¹ (Q − h − G − F): differentiating H q̈ = Q − h − G − F at fixed Q gives
H ∂q̈/∂x + ∂τ/∂x |_{q̈} = 0, so

    ∂q̈/∂Q = H⁻¹,   ∂q̈/∂q = −H⁻¹ ∂τ/∂q |_{q̈ = fd},   ∂q̈/∂q̇ = −H⁻¹ ∂τ/∂q̇ |_{q̈ = fd},

with q̈ from the program of ``fd`` (the unrolled LDLᵀ solve), H⁻¹ as the derivative of that
program with respect to Q (its triangular solves applied to the unit vectors, the factors of H
reused: H⁻¹ costs no second factorisation), and ∂τ/∂q, ∂τ/∂q̇ evaluated at that q̈ (the same
recursion as for inverse dynamics).  Armature and viscous friction are differentiated like the
rest; the Coulomb term's derivative is taken as zero (exact away from q̇_j = 0, where it jumps).
Element (i, k) of every matrix is the derivative of component i with respect to variable k.
"""
from __future__ import annotations

import symengine as se

from anadyn.symbolic.program import Program, _live
from anadyn.symbolic.tangent import MODES, _assemble, _Namer, differentiate

TAU_PARTS = ("dtau_dq", "dtau_ddq")          # ∂τ/∂q, ∂τ/∂q̇ (C names of the API)
FD_PARTS = ("dddq_dq", "dddq_ddq", "Hinv")    # ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂Q = H⁻¹


def tau_derivatives(tau: Program, search: int = 0, greedy: Program | None = None,
                    modes=MODES) -> Program:
    """The program ``tau_derivatives(q, dq, ddq)`` → (∂τ/∂q, ∂τ/∂q̇), each N×N row-major
    (module docstring), accumulated through the program ``tau`` in the cheapest of the orders
    ``modes`` (:func:`~anadyn.symbolic.tangent.differentiate`); ``search``: that many
    perturbed vertex eliminations compared too (:func:`~anadyn.symbolic.tangent.searched`), with
    the greedy accumulations' best ``greedy`` (``tau_derivatives(tau)``) when already computed."""
    return differentiate(tau, ("q", "dq"), name="tau_derivatives", parts=TAU_PARTS, search=search,
                         greedy=greedy, modes=modes,
                         doc="Derivatives of inverse dynamics: dtau_dq[i,k] = d tau_i / d q_k, "
                             "dtau_ddq[i,k] = d tau_i / d dq_k (d tau / d ddq = H; Coulomb "
                             "friction's derivative taken as zero).")


def hinv(fd: Program, modes=MODES) -> Program:
    """The program of H⁻¹ = ∂q̈/∂Q (module docstring) that :func:`fd_derivatives` reads: the
    derivative of the program ``fd`` of forward dynamics with respect to Q, accumulated in the
    cheapest of the orders ``modes``."""
    return differentiate(fd, ("Q",), name="fd_derivatives", parts=("Hinv",), doc="", modes=modes)


def fd_derivatives(fd: Program, dtau: Program, ddq, modes=MODES,
                   inv: Program | None = None) -> Program:
    """The program ``fd_derivatives(q, dq, Q)`` → (∂q̈/∂q, ∂q̈/∂q̇, H⁻¹), each N×N row-major
    (module docstring): ``fd`` the program of forward dynamics, ``dtau`` that of
    :func:`tau_derivatives`, ``ddq`` the symbols q̈_j that ``dtau`` reads; H⁻¹ = ∂q̈/∂Q
    accumulated in the cheapest of the orders ``modes`` — ``inv``: ``hinv(fd, modes)`` when
    already computed (for several ``dtau`` on one ``fd``), not accumulated again."""
    N = fd.n_joints
    inv = hinv(fd, modes) if inv is None else inv
    mine = {s for s, _ in fd.assignments}        # all of fd's (q̈ too), then the tangents
    assignments = list(fd.assignments) + [(s, e) for s, e in inv.assignments if s not in mine]
    fresh = _Namer({str(s) for s, _ in assignments} | {str(s) for s, _, _ in inv.reads})
    by_expr = {e: s for s, e in assignments}
    # q̈ = fd(q, q̇, Q), then the program of ∂τ read at that q̈
    sub: dict = {}
    x = list(fd.outputs)
    for j, s in enumerate(ddq):
        e = x[j]
        if e.is_Symbol:
            sub[s] = e
        else:
            sub[s] = _name(f"fd_ddq{j + 1}", e, assignments, fresh, by_expr)
    for s, e in dtau.assignments:
        e = _replaced(e, sub)
        have = by_expr.get(e)
        if have is not None:            # the same quantity (s_j, c_j, …) computed once
            sub[s] = have
            continue
        t = fresh(str(s))               # s itself unless its name is in use
        assignments.append((t, e))
        by_expr[e] = t
        if t != s:
            sub[s] = t
    A = [_replaced(e, sub) for e in dtau.outputs]
    Hinv = list(inv.outputs)

    def named(base, M):
        return [[M[i * N + k] if M[i * N + k].is_Atom or M[i * N + k] == 0 else
                 _name(f"{base}{i + 1}_{k + 1}", M[i * N + k], assignments, fresh, by_expr)
                 for k in range(N)] for i in range(N)]

    Hi = named("Hinv", Hinv)
    dq_, ddq_ = named("dtau_dq", A[:N * N]), named("dtau_ddq", A[N * N:])

    def neg_product(B):
        return [-se.Add(*[Hi[i][m] * B[m][k] for m in range(N) if Hi[i][m] != 0 and B[m][k] != 0])
                for i in range(N) for k in range(N)]

    outputs = neg_product(dq_) + neg_product(ddq_) + [Hi[i][k] for i in range(N)
                                                      for k in range(N)]
    assignments = _live(assignments, outputs)
    doc = ("Derivatives of forward dynamics: dddq_dq[i,k] = d ddq_i / d q_k, dddq_ddq[i,k] = "
           "d ddq_i / d dq_k, Hinv = d ddq / d Q = H^-1 (Coulomb friction's derivative taken "
           "as zero).")
    parts = tuple((p, (N, N)) for p in FD_PARTS)
    return _assemble(Program("fd_derivatives", fd.inputs, tuple(fd.reads) + tuple(dtau.reads),
                             (), (), (), "", n_joints=N),
                     "fd_derivatives", doc, assignments, outputs, (3 * N * N,), parts, {})


def _replaced(e, sub: dict):
    """``e.xreplace(sub)`` for ``sub`` a dict of symbols, passing only the symbols ``e`` has
    (xreplace converts the whole dict at every call: the full one would make the loop over the
    assignments quadratic).  It is called even when none is there: xreplace rebuilds every sum,
    which sets the order of its terms, and that order is printed."""
    if not sub:
        return e
    return e.xreplace({s: sub[s] for s in e.free_symbols if s in sub})


def _name(base, e, assignments, fresh, by_expr):
    """``e`` as an assignment (an existing one of the same right-hand side, or a new one)."""
    have = by_expr.get(e)
    if have is not None:
        return have
    s = fresh(base)
    assignments.append((s, e))
    by_expr[e] = s
    return s


__all__ = ["tau_derivatives", "fd_derivatives", "hinv", "TAU_PARTS", "FD_PARTS"]
