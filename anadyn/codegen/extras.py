"""The extras of a derivation as text: energies, drive power and joint reactions.

:func:`render_energy`, :func:`render_power` and :func:`render_reactions` write the closed forms of
:mod:`anadyn.dynamics.energy` and :mod:`anadyn.dynamics.reactions` in the layout of
:mod:`anadyn.codegen.text` (named quantities grouped by kind, then the results).  Each takes the
sealed derivation and builds its extras in a child layer of its definitions (or takes the result
object when the caller has one).
"""
from __future__ import annotations

from anadyn.codegen.text import _definitions as text_definitions
from anadyn.codegen.text import fmt

__all__ = ["render_energy", "render_power", "render_reactions"]


GROUPS = [("param", "parameter sums"), ("mass", "subsystem masses m_j"),
          ("trig", "sines and cosines"), ("dc", "direction cosines xi_j^eta = xi_j . eta"),
          ("omega", "quasi-velocities (1.8)"), ("domega", "quasi-accelerations (1.9-1.10)"),
          ("omega0", "angular velocities, observer (base) axes"),
          ("velocity", "pole velocities v_j (observer axes)"),
          ("moment", "first moments, bold moments mb_j, joint moments M_j"),
          ("inertia", "current inertia about the pole, observer axes (J^xy = -tensor_xy)"),
          ("acc", "pole accelerations ddr_j, gravity included (frame j)"),
          ("force", "joint forces F_j (frame j)")]


def _definitions(defs, exprs, skip=()) -> list[str]:
    return text_definitions(defs, exprs, GROUPS, skip)


def render_energy(dyn, en=None) -> str:
    """The kinetic energy per body (paper 2 form) and the potential energy, as text."""
    from anadyn.dynamics.energy import energy

    en = energy(dyn) if en is None else en
    out = ["Kinetic energy (observer axes, pole O_j):",
           "  E_kj = 1/2 m_oj v_j^2 + v_j.(w_j x s_j)"
           " + 1/2 (J^x w_x^2 + J^y w_y^2 + J^z w_z^2) - J^yz w_y w_z - J^xz w_x w_z"
           " - J^xy w_x w_y",
           "and potential energy E_pj = -m_oj g.r_Cj, E_p = -m_1 g.R_1 - g.mb_1", ""]
    pieces = [x for b in en.bodies for x in (b.translational, b.cross, b.rotational, b.V)]
    out += _definitions(en.defs, pieces + [en.Ep], skip=("energy",))
    out.append("")
    for b in en.bodies:
        out.append(f"  Ek{b.j} = {_sum_text(b.translational, b.cross, b.rotational)}")
    out.append(f"  Ek = {' + '.join(f'Ek{b.j}' for b in en.bodies)}")
    out.append("")
    for b in en.bodies:
        out.append(f"  Ep{b.j} = {fmt(en.defs.get(b.V).expr) if en.defs.get(b.V) else fmt(b.V)}")
    out.append(f"  Ep = {fmt(en.Ep)}")
    return "\n".join(out)


def _sum_text(*parts) -> str:
    txt = [fmt(p) for p in parts if p != 0]
    return " + ".join(f"({t})" for t in txt) if txt else "0"


def render_power(dyn, pw=None) -> str:
    """The drive power with the gyroscopic forces dropped, and the op counts of both formulas."""
    from anadyn.dynamics.energy import closure_ops, drive_power

    pw = drive_power(dyn) if pw is None else pw
    a, b = closure_ops(pw.defs, [pw.full]), closure_ops(pw.defs, [pw.nogyro])
    out = ["Drive power W_e = sum_j Q_j dq_j (Q of form 1), and with the gyroscopic forces dropped",
           "W_e = dq.H.ddq + sum pi_abc dq_a dq_b dq_c + G.dq   (pi: the power-carrying part",
           "h - g of form 3, collected by monomial; its value is dq.Hdot.dq/2)", ""]
    for (i, j, k), x in pw.cubic.items():
        out.append(f"  pi{i + 1}{j + 1}{k + 1} = {fmt(x)}")
    out.append("")
    out.append(f"  operations, sum Q_j dq_j (form 1):  {a.mul} mul, {a.add} add, {a.div} div, "
               f"{a.trig} trig")
    out.append(f"  operations, gyroscopic dropped:     {b.mul} mul, {b.add} add, {b.div} div, "
               f"{b.trig} trig")
    return "\n".join(out)


def render_reactions(dyn, R=None) -> str:
    """F_j, M_j of every joint (frame j) with the definitions of the form-1 recursion they rest
    on, their driving component and the reaction wrench."""
    from anadyn.dynamics.reactions import joint_reactions

    R = joint_reactions(dyn) if R is None else R
    out = ["Joint reactions: F_j, M_j on body j from body j-1, about the pole O_j, frame j",
           "(the recursion F_j = m_oj ddr_j + dw_j x s_j + w_j x (w_j x s_j) + D_j+1 F_j+1,",
           " M_j = dK_j + s_j x ddr_j + D_j+1 M_j+1 + R_j+1 x D_j+1 F_j+1, s_j = m_cj c_j)", ""]
    exprs = [x for jr in R for x in (*jr.F, *jr.M, *jr.F_react, *jr.M_react)]
    out += _definitions(R.defs, exprs, skip=("reaction",))
    out.append("")
    for jr in R:
        F = ", ".join(fmt(x) for x in jr.F)
        M = ", ".join(fmt(x) for x in jr.M)
        out.append(f"  joint {jr.j} ({jr.type}): F{jr.j} = ({F}),  M{jr.j} = ({M})")
        out.append(f"    driving component Q{jr.j} = {fmt(jr.Q)}")
        rf = ", ".join(fmt(_written(R.defs, x)) for x in jr.F_react)
        rm = ", ".join(fmt(_written(R.defs, x)) for x in jr.M_react)
        out.append(f"    reaction force ({rf}), reaction moment ({rm})")
    return "\n".join(out)


def _written(defs, x):
    d = defs.get(x)
    return d.expr if d is not None and d.kind == "reaction" else x
