"""The text backend: the three forms in readable plain text, for ``anadyn derive``.

Printer (:func:`fmt`, SymEngine's text with ``^`` for powers and long fractions as decimals) +
template (``templates/text_document.j2``), as every backend.

Layout of each form: a heading, the named intermediate quantities the equations use (grouped:
parameters, sines and cosines, direction cosines, quasi-velocities, …) in dependency order,
then one equation per joint.
"""
from __future__ import annotations

import symengine as se

from anadyn.symbolic.ops import count_ops
from anadyn.codegen.template import render as render_template

GROUPS = [("param", "parameter sums"), ("mass", "subsystem masses m_j"),
          ("trig", "sines and cosines"), ("dc", "direction cosines xi_j^eta = xi_j . eta"),
          ("omega", "quasi-velocities (1.8)"), ("domega", "quasi-accelerations (1.9-1.10)")]


# the name of the friction vector in the text (F_j names the driving force of a prismatic joint)
FRICTION = "Ff"


def fmt(e) -> str:
    """An expression for reading: exact fractions with long denominators (numbers of imported
    robots) as 12-digit decimals."""
    e = se.sympify(e)
    sub = {}
    for a in _numbers(e):
        if a.is_Rational and not a.is_Integer and abs(int(a.get_num_den()[1])) > 1000:
            sub[a] = se.Float(float(a), dps=12)
    if sub:
        e = e.xreplace(sub)
    return str(e).replace("**", "^")


def _numbers(e):
    out, stack = set(), [e]
    while stack:
        x = stack.pop()
        if x.is_Number:
            out.add(x)
        else:
            stack.extend(x.args)
    return out


def _definitions(defs, exprs, groups=None, skip=()) -> list[str]:
    """The named quantities ``exprs`` need (from the layer ``defs``), grouped by kind under a
    title each, in dependency order (:func:`anadyn.symbolic.defs.grouped`)."""
    from anadyn.symbolic.defs import grouped

    groups = GROUPS if groups is None else groups
    titles = dict(groups)
    closure = [d for d in defs.closure(exprs) if d.kind not in skip]
    lines = []
    for kind, continued, ds in grouped(closure, [k for k, _ in groups]):
        title = titles.get(kind, "other intermediate quantities")
        lines.append(f"  # {title}{' (continued)' if continued else ''}")
        lines += [f"  {d.name} = {fmt(d.expr)}" for d in ds]
    return lines


def _joint_label(dyn, j) -> str:
    b = dyn.model.bodies[j]
    t = b.joint.type
    what = "F" if t.name == "prismatic" else "M"
    return f"{what}{j + 1}", f"{t.name} joint {b.joint.name or j + 1} ({t.unit})"


def _quadratic(dyn, coeffs: dict) -> str:
    """Σ coeff·q̇_k q̇_l, centrifugal (k = l) terms first, then Coriolis (k < l)."""
    if not coeffs:
        return "0"
    cf = [(k, l) for (k, l) in coeffs if k == l]
    co = [(k, l) for (k, l) in coeffs if k != l]
    parts = []
    for k, l in sorted(cf) + sorted(co):
        v = f"dq{k + 1}^2" if k == l else f"dq{k + 1}*dq{l + 1}"
        parts.append(f"({fmt(coeffs[(k, l)])})*{v}")
    return " + ".join(parts)


def form1(dyn) -> str:
    """The first form as text: the named quantities its equations use (parameter sums, subsystem
    masses, s_j and c_j, direction cosines, quasi-velocities ω_i^ξ (1.8), quasi-accelerations
    ω̇_i^ξ (1.9–1.10)), then F_j or M_j = Q_j of each joint, written out."""
    Q = dyn.form1_written
    out = ["Form 1: driving forces and moments in quasi-accelerations and quasi-velocities", ""]
    out += _definitions(dyn.defs, Q)
    out.append("")
    for j, e in enumerate(Q):
        name, label = _joint_label(dyn, j)
        out.append(f"  {name} = {fmt(e)}      # {label}")
    return "\n".join(out)


def form2(dyn) -> str:
    """The second form H(q) q̈ + h + G(q) + F(q̇) = Q as text: the named quantities, the upper
    triangle H_jk (j ≤ k, H_kj = H_jk, the armature on the diagonal), h_j (with
    quasi-velocities), G_j and, with friction, the lines ``Ff<j> = F_j(q̇_j)``, then Q_j = Σ_k
    H_jk q̈_k + h_j + G_j (+ Ff_j) for each joint."""
    N = dyn.N
    H, h, G = dyn.H, dyn.h_written, dyn.G
    if any(f != 0 for f in dyn.F):
        out = ["Form 2: H(q) ddq + h + G(q) + Ff(dq) = Q   (H symmetric: upper triangle shown, "
               "H_kj = H_jk;", "  Ff the joint friction, sign(dq) = +1, -1 or 0)", ""]
    elif dyn.model.has_drives:
        out = ["Form 2: H(q) ddq + h + G(q) = Q   (H symmetric: upper triangle shown, "
               "H_kj = H_jk;", "  the armature is on the diagonal of H)", ""]
    else:
        out = ["Form 2: H(q) ddq + h + G(q) = Q   (H symmetric: upper triangle shown, "
               "H_kj = H_jk)", ""]
    upper = [H[j][k] for j in range(N) for k in range(j, N)]
    out += _definitions(dyn.defs, [*upper, *h, *G])
    out.append("")
    for j in range(N):
        for k in range(j, N):
            if H[j][k] != 0:
                out.append(f"  H{j + 1}_{k + 1} = {fmt(H[j][k])}")
    out.append("")
    for j in range(N):
        out.append(f"  h{j + 1} = {fmt(h[j])}")
    for j in range(N):
        out.append(f"  G{j + 1} = {fmt(G[j])}")
    F = dyn.F
    friction = any(f != 0 for f in F)
    if friction:
        for j in range(N):
            out.append(f"  {FRICTION}{j + 1} = {fmt(F[j])}")
    out.append("")
    for j in range(N):
        name, label = _joint_label(dyn, j)
        terms = [f"H{min(j, k) + 1}_{max(j, k) + 1}*ddq{k + 1}" for k in range(N) if H[j][k] != 0]
        terms += [f"h{j + 1}"] + ([f"G{j + 1}"] if G[j] != 0 else [])
        terms += [f"{FRICTION}{j + 1}"] if F[j] != 0 else []
        out.append(f"  {name} = {' + '.join(terms)}      # {label}")
    return "\n".join(out)


def form3(dyn) -> str:
    """The third form as text: for each joint h_j = Σ_{k≤l} c_jkl q̇_k q̇_l (centrifugal terms
    q̇_k² first, then Coriolis q̇_k q̇_l), the gyroscopic forces g_j and the power-carrying
    part h_j − g_j = (½ Ḣ q̇)_j."""
    f3 = dyn.form3
    N = dyn.N
    out = ["Form 3: h in generalized velocities, as centrifugal (dq_k^2) and Coriolis "
           "(dq_k*dq_l)",
           "terms; g_j are the gyroscopic forces (Christoffel rule: h = C dq, C = Hdot/2 + S with",
           "S skew, g = S dq, so sum_j g_j dq_j = 0); h_j - g_j = (Hdot dq / 2)_j carries the "
           "power",
           ""]
    exprs = [x for part in (f3.c, f3.power, f3.gyro) for cj in part for x in cj.values()]
    out += _definitions(dyn.defs, exprs)
    out.append("")
    for j in range(N):
        out.append(f"  h{j + 1} = {_quadratic(dyn, f3.c[j])}")
        out.append(f"  g{j + 1} = {_quadratic(dyn, f3.gyro[j])}")
        out.append(f"  h{j + 1} - g{j + 1} = {_quadratic(dyn, f3.power[j])}")
    if any(f != 0 for f in dyn.F):
        out += ["", f"  Q = H(q) ddq + h + G(q) + {FRICTION}(dq), the friction {FRICTION} of "
                "form 2 (it does not enter h)"]
    return "\n".join(out)


def render(dyn, forms=("1", "2", "3")) -> str:
    """The text of ``anadyn derive``: a header (robot, source file name, joints, parameters),
    then the forms named in ``forms`` ("1", "2", "3"), in that order."""
    m = dyn.model
    parts = {"1": form1, "2": form2, "3": form3}
    return render_template("text_document.j2",
        name=m.name, title=m.title, source=_source_name(m.source), N=m.N,
        joints=", ".join(f"{b.joint.name or i + 1} {b.joint.type.name}"
                         for i, b in enumerate(m.bodies)),
        params=", ".join(str(s) for s in dyn.params) or "none",
        forms=[parts[f](dyn) for f in forms])


def _source_name(source) -> str:
    """The description's file name (not the machine's folders: output is the same anywhere)."""
    from pathlib import PurePath

    return PurePath(str(source)).name if "/" in str(source) or "\\" in str(source) else str(source)


def ops_summary(exprs) -> dict:
    """The total operation counts of ``exprs`` as :meth:`Ops.as_dict` ({} for none)."""
    total = None
    for e in exprs:
        o = count_ops(e)
        total = o if total is None else total + o
    return total.as_dict() if total else {}

