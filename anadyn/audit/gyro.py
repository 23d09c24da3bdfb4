"""The gyroscopic forces of an audit file, judged as a set (Tait's definition).

The gyroscopic forces of a hand derivation are not unique (the paper extracts them by
inspection; anadyn's rule is the Christoffel one), so a ``g_j`` is not compared with anadyn's
g_j (the comparison is kept as information).  What must hold is that the file's g_j together
(those not given are 0) have zero power, Σ_j g_j q̇_j ≡ 0, and that each g_j is a quadratic form
in q̇.  The file's h_j (often written as ``… + g_j``) are compared with the derived h_j as every
other entry; when such an h_j is wrong and the set of g has non-zero power, the correction of
h_j is tried as a correction of its g_j, and kept when it makes the power zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.symbolic.display import text_of


@dataclass
class GyroCheck:
    """The verdict on the file's set of gyroscopic forces."""

    entries: list             # labels of the g entries
    status: str               # right | wrong
    power: se.Basic           # Σ g_j q̇_j of the file, displayed
    numeric_error: float
    corrections: dict         # label → corrected g_j (displayed) that make the power zero
    message: str = ""


def is_quadratic(e, dq) -> bool:
    """Whether every term of the expanded ``e`` has degree 2 in the velocities ``dq``."""
    if e == 0:
        return True
    dq = set(dq)
    for t in (e.args if e.is_Add else (e,)):
        deg = 0
        for f in (t.args if t.is_Mul else (t,)):
            if f in dq:
                deg += 1
            elif f.is_Pow and f.args[0] in dq:
                deg += int(f.args[1])
        if deg != 2:
            return False
    return True


def judge_entry(r, dyn) -> None:
    """Re-judge the result ``r`` of one g_j entry: right unless it is not a quadratic form in
    q̇ (its equality with anadyn's Christoffel g_j becomes a detail; the set is judged by
    :func:`gyroscopic`)."""
    hand = se.expand(r.hand)
    bad = [s for s in hand.free_symbols if s in set(dyn.ddq)]
    if bad or not is_quadratic(hand, dyn.dq):
        r.details.append("not a quadratic form in the generalized velocities")
    r.status = "right"
    j = r.entry.index[0] + 1
    if r.symbolic != "equal":
        r.details.append(f"differs from anadyn's g_{j} (Christoffel rule) by "
                         + text_of(r.diff) + "; the split is not unique")
    else:
        r.details.append(f"equals anadyn's g_{j} (Christoffel rule)")
    r.message = ""
    r.diff = se.Integer(0)
    if any(d.startswith("not a quadratic") for d in r.details):
        r.status = "wrong"
        r.message = "a gyroscopic force must be a quadratic form in the velocities"


def gyroscopic(auditor, results: list, refs: dict) -> GyroCheck | None:
    """The verdict on the set of g entries among ``results`` (None when there are none):
    zero power Σ_j g_j q̇_j, else the corrections of the g_j that the wrong h_j = … + g_j
    (``refs``: entry position → the entries its formula names) imply, when they make it zero.
    ``auditor`` (:class:`anadyn.audit.check.Auditor`) supplies the normal form, the numeric
    comparison, its tolerance and the display; the verdicts of the g entries are updated."""
    g = [r for r in results if r.entry.kind == "g"]
    if not g:
        return None
    dyn = auditor.dyn
    hand = {r.entry.index[0]: r.hand for r in g}
    P = se.Add(*[x * dyn.dq[j] for j, x in hand.items()])
    nP = auditor.nf(P)
    err = auditor.numeric_error(P, se.Integer(0)) if nP != 0 else 0.0
    labels = [r.entry.label for r in g]
    absent = [f"g_{j + 1}" for j in range(dyn.N) if j not in hand]
    zero = nP == 0 or (nP is None and err <= auditor.tol)
    note = (" (those not given, " + ", ".join(absent) + ", are 0)") if absent else ""
    if zero:
        return GyroCheck(labels, "right", se.Integer(0), 0.0, {},
                         f"the power of {', '.join(labels)}{note} is zero: a valid split")
    # try the corrections of wrong h_j = … + g_j as corrections of g_j
    corr = {}
    for r in results:
        e = r.entry
        if e.kind != "h" or r.ok:
            continue
        mine = [x for x in refs.get(e.position, []) if x.kind == "g" and x.index == e.index]
        if mine:
            corr[e.index[0]] = hand[e.index[0]] + (r.derived - r.hand)
    fixed = {}
    display = auditor.display
    if corr:
        P2 = se.Add(*[(corr.get(j, x)) * dyn.dq[j] for j, x in hand.items()])
        if auditor.nf(P2) == 0:
            fixed = {f"g_{j + 1}": display(x) for j, x in corr.items()}
            for r in g:
                if r.entry.index[0] in corr:
                    r.status = "wrong"
                    r.diff = display(corr[r.entry.index[0]] - r.hand)
                    r.message = ("with the correction of h_%d this g_%d makes the power "
                                 "zero" % (r.entry.index[0] + 1, r.entry.index[0] + 1))
    if not fixed:
        for r in g:
            r.status = "wrong"
            r.message = "the set of gyroscopic forces of the file has non-zero power"
    msg = (f"the power of {', '.join(labels)}{note} is not zero: "
           f"sum g_j dq_j = {text_of(display(P))}")
    if fixed:
        msg += "; corrected " + ", ".join(f"{k} = {text_of(v)}" for k, v in fixed.items()) \
            + " (from the corrections of h_j = ... + g_j) make it zero"
    return GyroCheck(labels, "wrong", display(P), err, fixed, msg)
