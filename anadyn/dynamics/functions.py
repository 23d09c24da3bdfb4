"""The functions every backend emits, defined once over a derivation's definitions.

A :class:`Function` names its inputs (among ``q``, ``dq``, ``ddq``, ``Q``), its flat list of
output expressions (row-major for a matrix) and the output shape; the driver
(:mod:`anadyn.derivation`) turns each into a straight-line program, and each backend (NumPy, C, …)
is a printer plus a template over those programs, so all backends emit the same functions.

:data:`STANDARD` are the equations of motion (computed by every derivation);
:func:`extra_functions` the energies, drive powers and joint wrenches, over the layer of
definitions of an :class:`~anadyn.dynamics.extras.Extras`.
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.symbolic.polynomial import quadratic_rows


@dataclass(frozen=True)
class Function:
    """One function every backend emits: its name, inputs (among ``q``, ``dq``, ``ddq``, ``Q``), the
    flat tuple of output expressions (row-major for a matrix) and their shape, a one-line ``doc``,
    further assignments after the definitions (``extra``, e.g. the LDLᵀ pivots of ``fd``) and the
    layer of definitions the outputs use."""

    name: str
    inputs: tuple        # argument names among "q", "dq", "ddq"
    outputs: tuple       # flat list of expressions (row-major for a matrix)
    shape: tuple         # output shape
    doc: str = ""
    extra: tuple = ()    # ((symbol, expr), …): further assignments after the definitions
    defs: object = None  # the layer of definitions the outputs use (None: the derivation's)
    parts: tuple = ()    # ((name, shape), …) of several output arrays (the outputs in order)


STANDARD = ("tau", "H", "h", "G", "h3", "gyro", "C", "fd", "F")   # "F" only with friction
KINEMATICS = ("fk", "jacobian", "fk_jacobian", "Jdot_dq")
DERIVATIVES = ("tau_derivatives", "fd_derivatives")
EXTRAS = ("Ek", "Ep", "Ek_bodies", "Ep_bodies", "power", "power_nogyro", "joint_F", "joint_M",
          "joint_F_body", "joint_M_body", "joint_F_reaction", "joint_M_reaction")


@dataclass(frozen=True)
class LDLT:
    """The symbolic solve of H x = b: the unknowns ``x``, the pivots ``D`` of H = L D Lᵀ and the
    named intermediate quantities (``assignments``, ((symbol, expr), …) in evaluation order)."""

    x: tuple
    D: tuple
    assignments: tuple


def ldlt_solve(H, b, prefix: str) -> LDLT:
    """x = H⁻¹ b for a symmetric positive-definite H, by an unrolled LDLᵀ factorisation
    that skips structural zeros (entries of L that are zero and no fill-in reaches):

        D_j  = H_jj − Σ_{k<j} L_jk² D_k,   L_ij = (H_ij − Σ_{k<j} L_ik L_jk D_k) / D_j   (i > j),
        L y = b,   z = y / D,   Lᵀ x = z   (y_j = b_j − Σ_{k<j} L_jk y_k,
                                            x_j = y_j / D_j − Σ_{k>j} L_kj x_k).

    ``H``: rows of expressions (only the lower triangle is read); ``b``: any right-hand side.
    Every D_j, L_ij, y_j, x_j that is not an atom (or minus an atom) is named
    ``{prefix}D{j}``, ``{prefix}L{i}_{j}``, ``{prefix}y{j}``, ``{prefix}x{j}`` (1-based).
    """
    N = len(b)
    assignments = []

    def name(base, e):
        e = se.sympify(e)
        if e.is_Atom or (e.is_Mul and len(e.args) == 2 and e.args[0] == -1):
            return e
        s = se.Symbol(prefix + base)
        assignments.append((s, e))
        return s

    L = [[se.Integer(0)] * N for _ in range(N)]
    D = [None] * N
    for j in range(N):
        D[j] = name(f"D{j + 1}", H[j][j] - se.Add(*[L[j][k] ** 2 * D[k] for k in range(j)]))
        for i in range(j + 1, N):
            num = H[i][j] - se.Add(*[L[i][k] * L[j][k] * D[k] for k in range(j)])
            L[i][j] = name(f"L{i + 1}_{j + 1}", num / D[j]) if num != 0 else se.Integer(0)
    y = []
    for j in range(N):
        y.append(name(f"y{j + 1}", b[j] - se.Add(*[L[j][k] * y[k] for k in range(j)])))
    x = [None] * N
    for j in reversed(range(N)):
        x[j] = name(f"x{j + 1}", y[j] / D[j] - se.Add(*[L[k][j] * x[k]
                                                        for k in range(j + 1, N)]))
    return LDLT(tuple(x), tuple(D), tuple(assignments))


def forward_solve(dyn) -> LDLT:
    """H q̈ = Q − h − G − F by :func:`ldlt_solve`: H from the composite subsystems (the armature
    I_a,j on its diagonal), h of form 2 (through the quasi-velocities), G the generalized gravity
    forces, F(q̇) the friction (:mod:`anadyn.dynamics.drives`), Q the symbols ``fd_Q{j}`` (the
    input ``Q`` of :func:`~anadyn.symbolic.program.build`)."""
    from anadyn.dynamics.drives import friction

    N = dyn.N
    Q = [se.Symbol(f"fd_Q{j + 1}") for j in range(N)]
    F = friction(dyn.model, dyn.dq)
    b = [Q[j] - dyn.h_quasi[j] - dyn.moments.G[j + 1] for j in range(N)]
    b = [x if F[j] == 0 else x - F[j] for j, x in enumerate(b)]
    return ldlt_solve(dyn.H_composite, b, "fd_")


def forward_dynamics(dyn, solve: LDLT | None = None) -> Function:
    """The function ``fd(q, dq, Q)``: q̈ = H⁻¹ (Q − h − G − F), the unrolled LDLᵀ solve of
    :func:`forward_solve` (pass ``solve`` when already computed, e.g. to keep its pivots)."""
    s = solve if solve is not None else forward_solve(dyn)
    return Function("fd", ("q", "dq", "Q"), s.x, (dyn.N,),
                    "Forward dynamics: ddq = H^-1 (Q - h - G) (unrolled LDL^T)."
                    if not dyn.model.has_friction else
                    "Forward dynamics: ddq = H^-1 (Q - h - G - F) (unrolled LDL^T).",
                    extra=s.assignments)


def standard_functions(dyn, names=None):
    """τ, H, h, G (forms 1–2), h and the gyroscopic forces of form 3, the Christoffel matrix,
    forward dynamics and, for a model with friction, the friction vector F(q̇) — only those in
    ``names`` when given (each built only when asked for)."""
    from anadyn.dynamics.drives import friction

    N = dyn.N
    drives = dyn.model.has_drives

    def christoffel():
        f3 = dyn.form3_raw          # the coefficients as derived: no writing-out needed for code
        C = [se.Add(*[f3.Gamma(j, k, l) * dyn.dq[l] for l in range(N)])
             for j in range(N) for k in range(N)]
        return Function("C", ("q", "dq"), tuple(C), (N, N), "Christoffel matrix: h = C dq.")

    builders = {
        "tau": lambda: Function("tau", ("q", "dq", "ddq"), dyn.tau, (N,),
                                "Q = H(q) ddq + h(q, dq) + G(q) (form 1)." if not drives else
                                "Q = H(q) ddq + h(q, dq) + G(q) + F(dq) (form 1, with the "
                                "armature and friction)."),
        "H": lambda: Function("H", ("q",), tuple(x for row in dyn.H_composite for x in row),
                              (N, N), "Inertia matrix H(q) (form 2, from the composite "
                              "subsystems), symmetric." + (" The armature is on the diagonal."
                                                           if drives else "")),
        "h": lambda: Function("h", ("q", "dq"), dyn.h_quasi, (N,),
                              "h(q, dq) through the quasi-velocities (form 2)."),
        "G": lambda: Function("G", ("q",), dyn.moments.G[1:], (N,),
                              "Generalized gravity forces G(q)."),
        "h3": lambda: Function("h3", ("q", "dq"), quadratic_rows(dyn.form3_raw.c, dyn.dq), (N,),
                               "h(q, dq) in generalized velocities (form 3)."),
        "gyro": lambda: Function("gyro", ("q", "dq"),
                                 quadratic_rows(dyn.form3_raw.gyro, dyn.dq), (N,),
                                 "Gyroscopic forces g(q, dq) of form 3 (zero power)."),
        "C": christoffel,
        "fd": lambda: forward_dynamics(dyn),
    }
    if dyn.model.has_friction:
        builders["F"] = lambda: Function(
            "F", ("dq",), friction(dyn.model, dyn.dq), (N,),
            "Joint friction F(dq): F_j = Fv_j dq_j + Fc+_j [dq_j > 0] - Fc-_j [dq_j < 0].")
    return [build() for name, build in builders.items() if names is None or name in names]


def kinematic_functions(dyn, tip):
    """The tip frame's pose T(q) (4×4), Jacobian J(q) (6×N) and twist J(q) q̇ (6), over the
    derivation's definitions (:mod:`anadyn.kinematics.tip`)."""
    N = dyn.N
    J = [x for row in tip.J for x in row]
    twist = [se.Add(*[tip.J[r][k] * dyn.dq[k] for k in range(N)]) for r in range(6)]
    return [
        Function("fk", ("q",), tuple(x for row in tip.T for x in row), (4, 4),
                 "Pose of the tip frame T(q), base frame (rotation, origin; last row 0 0 0 1)."),
        Function("jacobian", ("q",), tuple(J), (6, N),
                 "Geometric Jacobian of the tip frame J(q): rows 0-2 the velocity of its origin, "
                 "rows 3-5 the angular velocity, base frame (LOCAL_WORLD_ALIGNED)."),
        Function("fk_jacobian", ("q",), tuple(x for row in tip.T for x in row) + tuple(J),
                 (16 + 6 * N,), "T(q) and J(q) in one call (their sines and cosines shared).",
                 parts=(("T", (4, 4)), ("J", (6, N)))),
        Function("twist", ("q", "dq"), tuple(twist), (6,),
                 "The tip's twist J(q) dq (linear, angular velocity; base frame)."),
    ]


def energy_functions(ex):
    """E_k, E_p (total and per body) and the drive power two ways, over ``ex.defs``.

    E_k is the body-frame form (the quasi-velocities and the constant tensors: the fewest
    operations; :mod:`anadyn.dynamics.energy`), the rotors' ½ I_a,j q̇_j² included."""
    dyn, en, N = ex.dynamics, ex.energy, ex.dynamics.N
    full = se.Add(*[dyn.tau[j] * dyn.dq[j] for j in range(N)])     # Σ Q_j q̇_j, form 1
    d = ex.defs
    return [
        Function("Ek", ("q", "dq"), (en.Ek,), (1,),
                 "Kinetic energy E_k = sum_j E_kj (König's theorem about the poles, with the "
                 "cross term).", defs=d),
        Function("Ep", ("q",), (en.Ep,), (1,),
                 "Potential energy E_p = -m_1 g.R_1 - g.mb_1 (zero at the base origin).", defs=d),
        Function("Ek_bodies", ("q", "dq"), tuple(b.T for b in en.bodies), (N,),
                 "Kinetic energy of each body E_kj.", defs=d),
        Function("Ep_bodies", ("q",), tuple(b.V for b in en.bodies), (N,),
                 "Potential energy of each body E_pj = -m_oj g.r_Cj.", defs=d),
        Function("power", ("q", "dq", "ddq"), (full,), (1,),
                 "Drive power W_e = sum_j Q_j dq_j, Q of form 1.", defs=d),
        Function("power_nogyro", ("q", "dq", "ddq"), (ex.power.nogyro,), (1,),
                 "Drive power with the gyroscopic forces dropped: "
                 "dq.H.ddq + dq.Hdot.dq/2 + G.dq.", defs=d),
    ]


def reaction_functions(ex):
    """Joint wrenches (force on body j from body j-1, moment about O_j), (N, 3) each."""
    N, R, d = ex.dynamics.N, ex.reactions, ex.defs

    def flat(attr):
        return tuple(x for jr in R for x in getattr(jr, attr))

    return [
        Function("joint_F", ("q", "dq", "ddq"), flat("F_base"), (N, 3),
                 "F_j: force on body j from body j-1, base frame.", defs=d),
        Function("joint_M", ("q", "dq", "ddq"), flat("M_base"), (N, 3),
                 "M_j: moment on body j from body j-1 about the pole O_j, base frame.", defs=d),
        Function("joint_F_body", ("q", "dq", "ddq"), flat("F"), (N, 3),
                 "F_j in frame j.", defs=d),
        Function("joint_M_body", ("q", "dq", "ddq"), flat("M"), (N, 3),
                 "M_j about O_j in frame j.", defs=d),
        Function("joint_F_reaction", ("q", "dq", "ddq"), flat("F_react"), (N, 3),
                 "Reaction force (F_j less the driving force), frame j.", defs=d),
        Function("joint_M_reaction", ("q", "dq", "ddq"), flat("M_react"), (N, 3),
                 "Reaction moment (M_j less the driving moment), frame j.", defs=d),
    ]


def extra_functions(ex):
    """Every function of :data:`EXTRAS`, in that order."""
    return energy_functions(ex) + reaction_functions(ex)
