"""A robot-specific recursive Newton–Euler in CasADi SX: the AD baseline of the derivative bench.

The chain's numbers are baked into one straight-line SX graph of τ(q, q̇, q̈); CasADi's algorithmic
differentiation then gives ∂τ/∂q and ∂τ/∂q̇ (``ca.jacobian``), and its C code generator turns both
into C (bench/deriv_bench.py times them against anadyn's closed-form ``tau_derivatives``).

Conventions: those of :mod:`anadyn.numeric.reference` (frames parallel to the base at q = 0, unit
axis a_j fixed in frames j−1 and j, pole offset R_j = offset_j + ρ_j q_j a_j in frame j−1, first
moment m_j O_jC_j and inertia I_Oj about the pole, frame j).  Unlike the reference, the recursion
runs in the **body frames**, about the **poles** (the usual efficient form): with
R_j = Rot(a_j, q_j) for rotating joints (E for prismatic ones), mapping frame-j components to
frame j−1, and ω_0 = ε_0 = 0, ẍ_0 = −g (gravity as a base acceleration)::

    ω̄ = R_jᵀ ω_{j−1},  ω_j = ω̄ + σ_j q̇_j a_j,  ε_j = R_jᵀ ε_{j−1} + σ_j (q̈_j a_j + q̇_j ω̄ × a_j)
    ẍ_j = R_jᵀ (ẍ_{j−1} + ε_{j−1} × R_j + ω_{j−1} × (ω_{j−1} × R_j))
          + ρ_j q̈_j a_j + 2 ρ_j q̇_j ω̄ × a_j
    f_j = m_j ẍ_j + ε_j × c_j + ω_j × (ω_j × c_j)                (c_j = m_j O_jC_j)
    n_j = I_Oj ε_j + ω_j × I_Oj ω_j + c_j × ẍ_j                  (about O_j)
    F_j = f_j + R_{j+1} F_{j+1},  M_j = n_j + R_{j+1} M_{j+1} + R_{j+1} × (R_{j+1} F_{j+1})
    τ_j = a_j·M_j + ρ_j a_j·F_j  (rotating),  a_j·F_j  (prismatic);  + I_a,j q̈_j

(σ_j = 1 for rotating joints, 0 for prismatic; ρ_j = 0, 1, h/2π).  CasADi is imported lazily.
"""
from __future__ import annotations

from anadyn.model.model import NumericModel

__all__ = ["casadi_rnea", "tau_function", "dtau_function", "count_ops"]


def _ca():
    try:
        import casadi
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("CasADi is needed for this baseline: pip install casadi") from exc
    return casadi


def _num(x: float) -> float:
    """A baked-in number; exact zeros stay zeros, so that CasADi drops their terms."""
    return 0.0 if x == 0 else float(x)


def _mv(A, x):
    return [sum(A[r][k] * x[k] for k in range(3) if not _zero(A[r][k])) for r in range(3)]


def _mtv(A, x):
    return [sum(A[k][r] * x[k] for k in range(3) if not _zero(A[k][r])) for r in range(3)]


def _zero(x) -> bool:
    return isinstance(x, float) and x == 0.0


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(*vs):
    return [sum(v[k] for v in vs) for k in range(3)]


def _scale(s, v):
    return [s * x for x in v]


def _dot(a, b):
    return sum(a[k] * b[k] for k in range(3) if not (_zero(a[k]) or _zero(b[k])))


def _rot(a, c, s):
    """Rot(a, q) = cos q E + sin q [a]ₓ + (1 − cos q) a aᵀ, numeric a, symbolic c, s."""
    ax = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
    one_c = 1 - c
    R = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(3):
            e = 0.0
            if r == k:
                e = e + c
            if ax[r][k] != 0.0:
                e = e + ax[r][k] * s
            if a[r] * a[k] != 0.0:
                e = e + (a[r] * a[k]) * one_c
            R[r][k] = e
    return R


def casadi_rnea(nm: NumericModel, q, dq, ddq):
    """τ(q, q̇, q̈) (a list of N CasADi expressions) by the body-frame recursion of the module
    docstring, with the numbers of ``nm`` baked in; q, dq, ddq: indexable CasADi SX (or floats)."""
    ca = _ca()
    n = nm.N
    g = [_num(x) for x in nm.gravity]
    zero3 = [0.0, 0.0, 0.0]
    om_p, ep_p, acc_p = zero3, zero3, [-x for x in g]
    Rs, Ps, om, ep, acc, axes = [], [], [], [], [], []
    for j in range(n):
        a = [_num(x) for x in nm.axis[j]]
        rho = float(nm.rho[j])
        rotating = nm.types[j] != "prismatic"
        P = [_num(x) for x in nm.offset[j]]
        if rho != 0.0:
            P = [P[k] + rho * a[k] * q[j] if a[k] != 0.0 else P[k] for k in range(3)]
        if rotating:
            R = _rot(a, ca.cos(q[j]), ca.sin(q[j]))
        else:
            R = [[1.0 if r == k else 0.0 for k in range(3)] for r in range(3)]
        wbar = _mtv(R, om_p)
        # parent-frame acceleration of O_j, then into frame j
        x = _add(acc_p, _cross(ep_p, P), _cross(om_p, _cross(om_p, P)))
        x = _mtv(R, x)
        if rotating:
            w = _add(wbar, _scale(dq[j], a))
            e = _add(_mtv(R, ep_p), _scale(ddq[j], a), _scale(dq[j], _cross(wbar, a)))
        else:
            w, e = wbar, _mtv(R, ep_p)
        if rho != 0.0:
            x = _add(x, _scale(rho * ddq[j], a), _scale(2.0 * rho * dq[j], _cross(wbar, a)))
        Rs.append(R)
        Ps.append(P)
        om.append(w)
        ep.append(e)
        acc.append(x)
        axes.append(a)
        om_p, ep_p, acc_p = w, e, x
    tau = [None] * n
    F_c = M_c = None
    for j in reversed(range(n)):
        m = float(nm.mass[j])
        c = [_num(x) for x in nm.first_moment[j]]
        I = [[_num(x) for x in row] for row in nm.inertia[j]]
        w, e, x = om[j], ep[j], acc[j]
        f = _add(_scale(m, x), _cross(e, c), _cross(w, _cross(w, c)))
        nn = _add(_mv(I, e), _cross(w, _mv(I, w)), _cross(c, x))
        if F_c is not None:
            Rn, Pn = Rs[j + 1], Ps[j + 1]
            RF = _mv(Rn, F_c)
            f = _add(f, RF)
            nn = _add(nn, _mv(Rn, M_c), _cross(Pn, RF))
        F_c, M_c = f, nn
        a, rho = axes[j], float(nm.rho[j])
        if nm.types[j] == "prismatic":
            t = _dot(a, f)
        else:
            t = _dot(a, nn)
            if rho != 0.0:
                t = t + rho * _dot(a, f)
        Ia = float(nm.Ia[j])
        tau[j] = t + Ia * ddq[j] if Ia != 0.0 else t
    return tau


def _symbols(n: int):
    ca = _ca()
    return ca.SX.sym("q", n), ca.SX.sym("dq", n), ca.SX.sym("ddq", n)


def tau_function(nm: NumericModel, name: str = "tau", cse: bool = True):
    """``casadi.Function(name, [q, dq, ddq], [tau])``: the straight-line Newton–Euler τ."""
    ca = _ca()
    q, dq, ddq = _symbols(nm.N)
    tau = ca.vertcat(*casadi_rnea(nm, q, dq, ddq))
    return ca.Function(name, [q, dq, ddq], [tau], ["q", "dq", "ddq"], ["tau"], {"cse": cse})


def dtau_function(nm: NumericModel, name: str = "dtau", cse: bool = True):
    """``casadi.Function(name, [q, dq, ddq], [∂τ/∂q, ∂τ/∂q̇])`` by CasADi's AD of the
    Newton–Euler τ (``ca.jacobian``), dense N×N outputs (column-major, as CasADi stores them)."""
    ca = _ca()
    q, dq, ddq = _symbols(nm.N)
    tau = ca.vertcat(*casadi_rnea(nm, q, dq, ddq))
    Jq = ca.densify(ca.jacobian(tau, q))
    Jv = ca.densify(ca.jacobian(tau, dq))
    return ca.Function(name, [q, dq, ddq], [Jq, Jv], ["q", "dq", "ddq"],
                       ["dtau_dq", "dtau_ddq"], {"cse": cse})


def count_ops(f) -> dict[str, int]:
    """Operation counts of an SX function's instruction list: mul (× and x², 2x), add (+, −),
    div, trig (sin, cos), other (anything else arithmetic; negation is free, as in anadyn's
    count, and so are the loads, stores and constants)."""
    ca = _ca()
    kinds = {ca.OP_MUL: "mul", ca.OP_SQ: "mul", ca.OP_TWICE: "mul", ca.OP_ADD: "add",
             ca.OP_SUB: "add", ca.OP_DIV: "div", ca.OP_SIN: "trig", ca.OP_COS: "trig"}
    free = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER, ca.OP_NEG, ca.OP_ASSIGN}
    out = {"mul": 0, "add": 0, "div": 0, "trig": 0, "other": 0}
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in free:
            continue
        out[kinds.get(op, "other")] += 1
    return out
