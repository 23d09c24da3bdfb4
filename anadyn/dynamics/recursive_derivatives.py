"""∂τ/∂q and ∂τ/∂q̇ from the recursion itself: its adjoint, written out over named definitions.

The recursion of form 1 (:mod:`anadyn.kinematics.quasi`, :mod:`anadyn.dynamics.joint_forces`)
maps the state X_j = (ω_j, ω̇_j, r̈_j) of body j (frame-j components, gravity in r̈_0 = −g)
outward, X_j = Φ_j(X_{j−1}; q_j, q̇_j, q̈_j), and the wrenches (F_j, M_j) inward.  For each row i
the adjoint of τ_i = [rotates] a_i·M_i + ρ_i a_i·F_i runs the other way (Carpentier & Mansard's
analytical derivatives of RNEA, in body frames):

* wrench adjoints outward (joint i's twist in frame j at O_j, configuration only), j > i:

      M̄_i = σ_i a_i,  F̄_i = ρ_i a_i,  M̄_j = D_jᵀ M̄_{j−1},  F̄_j = D_jᵀ (F̄_{j−1} + M̄_{j−1} × R_j);

* the state adjoints of body j ≥ i from its own wrench (s_j = m_cj c_j, I_j at the pole):

      r̄̈_j ∋ m_oj F̄_j + M̄_j × s_j,   ω̄̇_j ∋ s_j × F̄_j + I_j M̄_j,
      ω̄_j ∋ F̄_j (ω_j·s_j) + s_j (F̄_j·ω_j) − 2 ω_j (F̄_j·s_j) + (I_j ω_j) × M̄_j + I_j (M̄_j × ω_j);

* pulled back inward, j = N..2 (μ = D_j r̄̈_j, ω = ω_{j−1}):

      r̄̈_{j−1} ∋ μ,   ω̄̇_{j−1} ∋ D_j ω̄̇_j + R_j × μ,
      ω̄_{j−1} ∋ D_j ω̄_j + q̇_j a′_j × D_j ω̄̇_j + μ (ω·R_j) + R_j (μ·ω) − 2 ω (μ·R_j)
                 + 2 ρ_j q̇_j a′_j × μ,

  a′_j = D_j a_j the axis in frame j−1 (a_j itself, but B_j a_j for a body turned by B_j, whose
  D_j = B_j Rot(a_j, q_j + θ_j): a Denavit–Hartenberg twin).  The terms D_j ω̄_j + q̇_j a′_j ×
  D_j ω̄̇_j + 2 ρ_j q̇_j a′_j × μ are taken as one rotation, D_j (ω̄_j + q̇_j a_j × (ω̄̇_j + 2 ρ_j r̄̈_j)):
  the cross products with a_j in frame j, where a_j is sparse (a unit vector in a Denavit–Hartenberg
  frame; a′_j is not: random6 3176 → 3083 weight).

The tangent of a rotation is a cross product with the axis: ∂(D_jᵀ v)/∂q_j = (D_jᵀ v) × a_j,
∂(D_j v)/∂q_j = D_j (a_j × v), so every quantity of body j built from rotated ones has
∂X_j/∂q_j = X_j × a_j (explicit in q_j, X_{j−1} held); with u_j = D_jᵀ ω_{j−1}, u̇_j = D_jᵀ ω̇_{j−1}:

      ∂τ_i/∂q_j  = σ_j [ω̄_j·(ω_j × a_j) + ω̄̇_j·(ω̇_j × a_j) + r̄̈_j·(r̈_j × a_j)]
                   + ρ_j r̄̈_j·(u̇_j × a_j + u_j × (u_j × a_j))
                   + [j > i] (σ_j a_j·(F_j × F̄_j + M_j × M̄_j) + ρ_j a_j·(F_j × M̄_j)),
      ∂τ_i/∂q̇_j = σ_j (ω̄_j·a_j + ω̄̇_j·(ω_j × a_j)) + 2 ρ_j r̄̈_j·(u_j × a_j) + [i = j] F_v,j

(σ_j = 1 for a joint that rotates; the Coulomb term's derivative is taken as zero).  Every
adjoint component is named once; :func:`recursive_tau_derivatives` returns the function whose
program (:func:`~anadyn.symbolic.program.build`, CSE included) is ``tau_derivatives``'s rival.
"""
from __future__ import annotations

import symengine as se

from anadyn.dynamics.derivatives import TAU_PARTS
from anadyn.dynamics.functions import Function
from anadyn.dynamics.joint_forces import backward
from anadyn.kinematics.quasi import forward
from anadyn.symbolic.algebra import PlainAlgebra, _cross, _dot, _mat, _matT
from anadyn.symbolic.algebra import _vadd as _add
from anadyn.symbolic.notation import AXES
from anadyn.symbolic.tangent import _Namer

ZERO = se.Integer(0)
Z3 = (ZERO, ZERO, ZERO)


def _scale(v, e):
    return tuple(e * x for x in v)


def _skew(v):
    """[v]×, the matrix of v × ·."""
    return ((ZERO, -v[2], v[1]), (v[2], ZERO, -v[0]), (-v[1], v[0], ZERO))


def _matmul(A, B):
    return tuple(tuple(se.Add(*[A[r][k] * B[k][c] for k in range(3)]) for c in range(3))
                 for r in range(3))


def _sub(A, B):
    return tuple(tuple(A[r][c] - B[r][c] for c in range(3)) for r in range(3))


def _b_matrix(w, s):
    """B = (ω·s) E + s ωᵀ − 2 ω sᵀ, the gradient of λ·(ω × (ω × s)) with respect to ω being B λ."""
    ws = _dot(w, s)
    return tuple(tuple(se.expand((ws if r == c else ZERO) + s[r] * w[c] - 2 * w[r] * s[c])
                       for c in range(3)) for r in range(3))


def _matrix(names, base, A):
    return tuple(tuple(names.scalar(f"{base}{AXES[r]}{AXES[c]}", A[r][c]) for c in range(3))
                 for r in range(3))


class _Names:
    """The assignments of the adjoints, in order: :meth:`scalar` names an expression that is not
    an atom (or a number times an atom) ``base`` (``base_2``, … on a clash: tangent's
    ``_Namer``), an expression already named by its first name; :meth:`vec` names the components
    of a vector ``{base}x``, ``{base}y``, ``{base}z``."""

    def __init__(self, taken):
        self.fresh = _Namer(taken)
        self.assignments: list = []
        self.by_expr: dict = {}

    def scalar(self, base: str, e):
        if e.is_Atom or (e.is_Mul and len(e.args) == 2 and e.args[0].is_Number
                         and e.args[1].is_Atom):
            return e
        have = self.by_expr.get(e)
        if have is None:
            have = self.by_expr[e] = self.fresh(base)
            self.assignments.append((have, e))
        return have

    def vec(self, base: str, v):
        return tuple(self.scalar(f"{base}{AXES[r]}", x) for r, x in enumerate(v))


def recursive_tau_derivatives(st) -> Function:
    """The function ``tau_derivatives(q, dq, ddq)`` → (∂τ/∂q, ∂τ/∂q̇), each N×N row-major, by the
    adjoint of the recursion of ``st`` (a :class:`~anadyn.derivation.Stages`; module docstring),
    over ``st``'s definitions: the recursion is run again over the plain algebra (equal
    quantities keep their names), the adjoints are the function's ``extra`` assignments."""
    model, fr, defs, N = st.model, st.frames, st.defs, st.N
    plain = PlainAlgebra(defs, fr.pairs)
    mo = forward(model, fr, plain)
    jf = backward(model, fr, mo, plain)
    dq = st.dq
    names = _Names([str(d.symbol) for d in defs] + [str(s) for s in st.params]
                   + [str(s) for s in st.q + st.dq + st.ddq])
    bodies = model.bodies
    sig = [None] + [b.joint.type.rotates for b in bodies]
    a, D, R, rho = fr.axis, fr.D, fr.R, fr.rho
    w, dw, ddr = mo.omega, mo.domega, mo.ddr
    F, M = jf.F, jf.M
    # per body j: u_j = D_jᵀ ω_{j−1}, u̇_j = D_jᵀ ω̇_{j−1}, and the explicit partials of X_j
    dX_q, dX_dq = [None], [None]
    for j in range(1, N + 1):
        aj = a[j]
        if sig[j]:
            u = _add(w[j], _scale(aj, -dq[j - 1]))
            wa = _cross(w[j], aj)
            ud = _add(dw[j], _scale(aj, -st.ddq[j - 1]), _scale(wa, -dq[j - 1]))
            xq = [wa, _cross(dw[j], aj), _cross(ddr[j], aj)]
            xdq = [aj, wa, Z3]
        else:
            u, ud, wa = w[j], dw[j], _cross(w[j], aj)
            xq, xdq = [Z3, Z3, Z3], [Z3, Z3, Z3]
        if rho[j] != 0:
            t = _add(_cross(ud, aj), _cross(u, _cross(u, aj)))
            xq[2] = _add(xq[2], _scale(t, rho[j]))
            xdq[2] = _add(xdq[2], _scale(_cross(u, aj), 2 * rho[j]))
        dX_q.append(tuple(names.vec(f"rd_dX{j}_{k}", v) for k, v in zip("wda", xq)))
        dX_dq.append(tuple(names.vec(f"rd_dV{j}_{k}", v) for k, v in zip("wda", xdq)))
    # the ω-gradients as matrices of body j (the same for every row i):
    #   ∇_ω [F̄·(ω × (ω × s)) + M̄·(ω × Iω)] = B^F F̄ + B^M M̄,  ∇_ω μ·(ω × (ω × R)) = B^R μ
    BF, BM, BR = [None], [None], [None]
    for j in range(1, N + 1):
        b = bodies[j - 1]
        BF.append(_matrix(names, f"rd_BF{j}", _b_matrix(w[j], b.first_moment)))
        Iw = names.vec(f"rd_Iw{j}", _mat(b.inertia, w[j]))
        BM.append(_matrix(names, f"rd_BM{j}", _sub(_skew(Iw), _matmul(b.inertia, _skew(w[j])))))
        BR.append(_matrix(names, f"rd_BR{j}", _b_matrix(w[j - 1], R[j])))
    # ∂(D_j F_j, D_j M_j)/∂q_j = D_j (a_j × F_j, a_j × M_j + ρ_j a_j × F_j) (R_j ∋ ρ_j q_j a_j)
    aF, aM = [None], [None]
    for j in range(1, N + 1):
        axF = _cross(a[j], F[j])
        aF.append(names.vec(f"rd_aF{j}", axF if sig[j] else Z3))
        aM.append(names.vec(f"rd_aM{j}", _add(_cross(a[j], M[j]) if sig[j] else Z3,
                                             _scale(axF, rho[j]))))
    dtau_dq = [[ZERO] * N for _ in range(N)]
    dtau_ddq = [[ZERO] * N for _ in range(N)]
    for i in range(1, N + 1):
        # wrench adjoints outward: joint i's twist in frame j
        Mb = [None] * (N + 1)
        Fb = [None] * (N + 1)
        Mb[i] = _scale(a[i], 1 if sig[i] else 0)
        Fb[i] = _scale(a[i], rho[i])
        for j in range(i + 1, N + 1):
            Mb[j] = names.vec(f"rd{i}_Mb{j}", _matT(D[j], Mb[j - 1]))
            Fb[j] = names.vec(f"rd{i}_Fb{j}", _matT(D[j], _add(Fb[j - 1], _cross(Mb[j - 1],
                                                                                R[j]))))
        # state adjoints: the bodies' own wrenches, then pulled back inward
        wb, dwb, ab = [Z3] * (N + 1), [Z3] * (N + 1), [Z3] * (N + 1)
        for j in range(N, 0, -1):
            b = bodies[j - 1]
            if j >= i:
                s, I, m = b.first_moment, b.inertia, se.sympify(b.mass)
                ab[j] = _add(ab[j], _scale(Fb[j], m), _cross(Mb[j], s))
                dwb[j] = _add(dwb[j], _cross(s, Fb[j]), _mat(I, Mb[j]))
                wb[j] = _add(wb[j], _mat(BF[j], Fb[j]), _mat(BM[j], Mb[j]))
            wb[j] = names.vec(f"rd{i}_wb{j}", wb[j])
            dwb[j] = names.vec(f"rd{i}_dwb{j}", dwb[j])
            ab[j] = names.vec(f"rd{i}_ab{j}", ab[j])
            xq, xdq = dX_q[j], dX_dq[j]
            eq = se.Add(_dot(wb[j], xq[0]), _dot(dwb[j], xq[1]), _dot(ab[j], xq[2]))
            if j > i:
                eq += _dot(Fb[j], aF[j]) + _dot(Mb[j], aM[j])
            dtau_dq[i - 1][j - 1] = eq
            edq = se.Add(_dot(wb[j], xdq[0]), _dot(dwb[j], xdq[1]), _dot(ab[j], xdq[2]))
            if j == i:
                edq += se.sympify(b.joint.viscous)
            dtau_ddq[i - 1][j - 1] = edq
            if j == 1:
                break
            # pull back X̄_j to X̄_{j−1}
            mu = names.vec(f"rd{i}_mu{j}", _mat(D[j], ab[j]))
            Ddw = names.vec(f"rd{i}_Ddwb{j}", _mat(D[j], dwb[j]))
            ab[j - 1] = _add(ab[j - 1], mu)
            dwb[j - 1] = _add(dwb[j - 1], Ddw, _cross(R[j], mu))
            # D_j (ω̄_j + q̇_j a_j × (ω̄̇_j + 2ρ_j r̄̈_j)) = D_j ω̄_j + q̇_j a′_j × (D_j ω̄̇_j + 2ρ_j μ):
            # the cross product with a_j in frame j (sparse there), then one rotation
            inner = [wb[j]]
            if sig[j]:
                inner.append(_scale(_cross(a[j], dwb[j]), dq[j - 1]))
            if rho[j] != 0:
                inner.append(_scale(_cross(a[j], ab[j]), 2 * rho[j] * dq[j - 1]))
            wb[j - 1] = _add(wb[j - 1], _mat(D[j], _add(*inner)), _mat(BR[j], mu))
    outputs = tuple(x for row in dtau_dq for x in row) + tuple(x for row in dtau_ddq for x in row)
    return Function("tau_derivatives", ("q", "dq", "ddq"), outputs, (2 * N * N,),
                    "Derivatives of inverse dynamics: dtau_dq[i,k] = d tau_i / d q_k, "
                    "dtau_ddq[i,k] = d tau_i / d dq_k (d tau / d ddq = H; Coulomb "
                    "friction's derivative taken as zero).",
                    extra=tuple(names.assignments),
                    parts=tuple((p, (N, N)) for p in TAU_PARTS))


__all__ = ["recursive_tau_derivatives"]
