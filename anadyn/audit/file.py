"""Reading an audit file (YAML): the ``where:`` quantities and the entries.

An audit file holds a user's formulas for entries of the equations of motion of one robot::

    robot: telegin-fig1              # optional: the robot the file is written for
    title: Telegin 2022, Example 1   # optional
    where:                           # optional: the user's own quantities, in order
      a: m_c5 + m_c6
    entries:                         # a list (or a mapping name: formula)
      - H_33: I_36^y + I_56^a*s_5**2
      - entry: H_55                  # the long form, with a citation
        value: I_56^a
        source: "§2.3, the matrix H"
        note: "any remark"

Entries (indices 1-based):

* ``H_jk`` (also ``Hjk``, ``H[j][k]``, ``H_{j,k}``) — the multiplier of q̈_k in equation j;
* ``h_j`` — the inertial forces of equation j (with quasi-velocities or in q̇ only: form 2 and
  form 3 have the same h_j);
* ``G_j`` — the gravity forces;
* ``Q_j`` (or ``F_j`` for a prismatic joint, ``M_j`` for a revolute or screw joint, ``tau_j``) —
  the whole driving force or moment, with q̈, ω̇ or both;
* ``g_j`` — the gyroscopic forces of equation j;
* ``power`` — Σ_j h_j q̇_j, the power of the inertial forces.

Only the file's shape is checked here (:class:`~anadyn.errors.InputError` naming the file and the
entry); the formulas are read by :mod:`anadyn.audit.formulas`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from anadyn.audit.tokens import canonical
from anadyn.errors import InputError

ENTRY_KEYS = {"entry", "value", "source", "note"}
TOP_KEYS = {"robot", "title", "source", "where", "entries"}


@dataclass
class Entry:
    """One entry of the file: which entry of the equations, and the hand formula for it."""

    name: str                 # as written in the file
    kind: str                 # H, h, G, Q, g, power
    index: tuple              # 0-based
    text: str                 # the hand formula
    source: str = ""
    note: str = ""
    position: int = 0         # 1-based place in the file

    @property
    def label(self) -> str:
        """The entry's name in the paper's style: H_23, h_5, M_3, power."""
        if self.kind == "power":
            return "power"
        if self.kind == "H":
            j, k = (i + 1 for i in self.index)
            return f"H_{j}{k}" if max(j, k) < 10 else f"H_{j},{k}"
        return f"{self.name[0] if self.kind == 'Q' else self.kind}_{self.index[0] + 1}"

    @property
    def latex(self) -> str:
        """The entry's name in LaTeX: H_{23}, h_{5}, M_{3}, \\sum_j h_j \\dot q_j."""
        if self.kind == "power":
            return r"\sum_j h_j \dot q_j"
        j = ",".join(str(i + 1) for i in self.index) if len(self.index) == 2 and \
            max(self.index) >= 9 else "".join(str(i + 1) for i in self.index)
        return f"{self.label.split('_')[0]}_{{{j}}}"

    @property
    def keys(self) -> set[str]:
        """The names by which a formula may refer to this entry (H_33 → H33, H3,3; M_6 → M6)."""
        keys = {canonical(self.name)} if re.fullmatch(r"[A-Za-z_0-9{}^]+", self.name) else set()
        if self.kind == "H":
            j, k = (i + 1 for i in self.index)
            keys |= {f"H{j}{k}", f"H{j},{k}"}
        elif self.kind != "power":
            j = self.index[0] + 1
            keys.add(f"{self.name[0] if self.kind == 'Q' else self.kind}{j}")
        return keys


@dataclass(frozen=True)
class AuditFile:
    """What an audit file holds, read and checked for shape."""

    path: str
    title: str                # the file's title, "" when it has none
    where: dict               # canonical key → (the name as written, its formula)
    entries: list             # [Entry] in the file's order


_H = re.compile(r"^H(?:_?\{?(\d+)[,_ ]?(\d*)\}?|\[(\d+)\]\[(\d+)\])$")
_ONE = re.compile(r"^(h|G|g|Q|F|M|tau)(?:_?\{?(\d+)\}?|\[(\d+)\])$")


def parse_entry_name(name: str, N: int, model, where) -> tuple[str, tuple]:
    """(kind, 0-based index) of an entry name, or InputError."""
    name = str(name).strip()
    if name in ("power", "P_h", "sum_h_dq"):
        return "power", ()
    m = _H.match(name)
    if m:
        if m.group(3):
            j, k = int(m.group(3)), int(m.group(4))
        elif m.group(2):
            j, k = int(m.group(1)), int(m.group(2))
        else:
            d = m.group(1)
            if len(d) != 2 or N >= 10:
                raise InputError(f"entry '{name}': write H_jk as H[j][k] or H_{{j,k}}", **where)
            j, k = int(d[0]), int(d[1])
        for x in (j, k):
            if not 1 <= x <= N:
                raise InputError(f"entry '{name}': there is no joint {x} (the robot has {N})",
                                 **where)
        return "H", (j - 1, k - 1)
    m = _ONE.match(name)
    if m:
        j = int(m.group(2) or m.group(3))
        if not 1 <= j <= N:
            raise InputError(f"entry '{name}': there is no joint {j} (the robot has {N})",
                             **where)
        kind = m.group(1)
        if kind in ("F", "M"):
            t = model.bodies[j - 1].joint.type.name
            want = "F" if t == "prismatic" else "M"
            if kind != want:
                raise InputError(f"entry '{name}': joint {j} is {t}; its drive is {want}_{j} "
                                 f"(or Q_{j})", **where)
        return ("Q" if kind in ("F", "M", "tau") else kind), (j - 1,)
    raise InputError(f"entry '{name}' is not an entry of the equations (H_jk, h_j, G_j, g_j, "
                     "Q_j/F_j/M_j or power)", **where)


def load_audit(path, dyn) -> AuditFile:
    """The title, the ``where:`` section and the entries of the audit file ``path`` for the
    derivation ``dyn`` (InputError naming the file and the entry for bad input)."""
    path = Path(path)
    src = str(path)
    if not path.exists():
        raise InputError(f"{src}: no such file")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" (line {mark.line + 1})" if mark is not None else ""
        raise InputError(f"{src}: not valid YAML{at}: {getattr(e, 'problem', e)}") from None
    if not isinstance(data, dict):
        raise InputError(f"{src}: expected a mapping with 'entries' (and optionally 'where')")
    extra = set(data) - TOP_KEYS
    if extra:
        raise InputError(f"{src}: unknown key(s) {', '.join(sorted(map(str, extra)))} "
                         f"(allowed: {', '.join(sorted(TOP_KEYS))})")
    robot = data.get("robot")
    if robot is not None and str(robot) != dyn.model.name:
        raise InputError(f"{src}: the file is written for the robot '{robot}', not "
                         f"'{dyn.model.name}'")
    where = data.get("where") or {}
    if not isinstance(where, dict):
        raise InputError(f"{src}: 'where' must be a mapping name: formula")
    defs = {}
    for k, v in where.items():
        try:
            key = canonical(str(k))
        except ValueError:
            raise InputError(f"{src}: where: '{k}' cannot be a name") from None
        if key in defs:
            raise InputError(f"{src}: where: '{k}' is defined twice")
        if isinstance(v, bool) or not isinstance(v, (str, int, float)):
            raise InputError(f"{src}: where: '{k}': expected a formula")
        defs[key] = (str(k), str(v))
    raw = data.get("entries")
    if raw is None:
        raise InputError(f"{src}: no 'entries'")
    if isinstance(raw, dict):
        items = [{k: v} for k, v in raw.items()]
    elif isinstance(raw, list):
        items = raw
    else:
        raise InputError(f"{src}: 'entries' must be a list (or a mapping name: formula)")
    entries = []
    for pos, it in enumerate(items, start=1):
        wh = {"source": src}
        if not isinstance(it, dict):
            raise InputError(f"{src}: entry {pos}: expected 'NAME: formula' or a mapping with "
                             "'entry' and 'value'")
        if "entry" in it:
            bad = set(it) - ENTRY_KEYS
            if bad:
                raise InputError(f"{src}: entry {pos}: unknown key(s) "
                                 f"{', '.join(sorted(map(str, bad)))}")
            name, value = it.get("entry"), it.get("value")
        elif len(it) == 1:
            name, value = next(iter(it.items()))
        else:
            raise InputError(f"{src}: entry {pos}: expected one 'NAME: formula' or the keys "
                             "'entry' and 'value'")
        if value is None or isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise InputError(f"{src}: entry {pos} ({name}): expected a formula")
        kind, index = parse_entry_name(str(name), dyn.N, dyn.model, wh)
        entries.append(Entry(str(name), kind, index, str(value), str(it.get("source") or ""),
                             str(it.get("note") or ""), pos))
    return AuditFile(src, str(data.get("title") or ""), defs, entries)
