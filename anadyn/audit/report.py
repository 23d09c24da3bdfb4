"""Rendering an audit report: text for the terminal, JSON, and a Markdown page section.

The expressions of a :class:`~anadyn.audit.check.Report` are already in the paper's notation;
here they are printed as text (:func:`anadyn.symbolic.display.text_of`, ``^`` for powers) or as
LaTeX (:class:`anadyn.codegen.latex_backend.LatexPrinter`: ``I_{56}^{z}``, ``x_{5}^{z}``).
"""
from __future__ import annotations

import json

from anadyn.audit.check import Report
from anadyn.codegen.latex_backend import LatexPrinter
from anadyn.symbolic.display import text_of


def render_text(rep: Report) -> str:
    """The report as lines of text: one per entry (right, or WRONG with the message, derived −
    hand and the derived entry), the gyroscopic verdict, and the counts."""
    out = [f"audit of {rep.file} against {rep.robot} ({rep.title})"]
    w = max([len(r.entry.label) for r in rep.results] + [5])
    for r in rep.results:
        e = r.entry
        src = f"   [{e.source}]" if e.source else ""
        extra = ""
        if e.kind == "g":
            j = e.index[0] + 1
            same = any(d.startswith("equals") for d in r.details)
            extra = (f" (a gyroscopic force; {'equals' if same else 'differs from'} anadyn's "
                     f"Christoffel g_{j}{'' if same else ': the split is not unique'})")
        if r.ok:
            out.append(f"  {e.label:<{w}}  right{extra}{src}")
        else:
            out.append(f"  {e.label:<{w}}  WRONG: {r.message}{src}")
            if r.diff != 0:
                out.append(f"  {'':<{w}}    derived - hand = {text_of(r.diff)}")
            if r.corrected is not None and e.kind != "g":
                out.append(f"  {'':<{w}}    derived: {e.label} = {text_of(r.corrected)}")
    if rep.gyro is not None:
        out.append(f"  gyroscopic forces: {'right' if rep.gyro.status == 'right' else 'WRONG'}: "
                   f"{rep.gyro.message}")
    n_ok = sum(r.ok for r in rep.results)
    out.append(f"{n_ok} right, {len(rep.results) - n_ok} wrong"
               + ("" if rep.gyro is None else
                  f"; gyroscopic power {'zero' if rep.gyro.status == 'right' else 'NOT zero'}"))
    return "\n".join(out) + "\n"


def to_json(rep: Report) -> dict:
    """The report as one JSON-ready object: per entry its verdict, messages, and the difference
    and the derived entry as text and LaTeX."""
    pr = LatexPrinter(None)
    entries = []
    for r in rep.results:
        e = r.entry
        entries.append({
            "entry": e.label, "name": e.name, "kind": e.kind,
            "index": [i + 1 for i in e.index], "source": e.source, "note": e.note,
            "hand": e.text, "status": r.status, "symbolic": r.symbolic,
            "numeric_error": r.numeric_error, "message": r.message,
            "difference": text_of(r.diff), "difference_latex": pr(r.diff),
            "derived": None if r.corrected is None else text_of(r.corrected),
            "derived_latex": None if r.corrected is None else pr(r.corrected),
            "details": r.details})
    g = rep.gyro
    return {"robot": rep.robot, "file": rep.file, "title": rep.file_title, "ok": rep.ok,
            "right": sum(r.ok for r in rep.results),
            "wrong": sum(not r.ok for r in rep.results), "entries": entries,
            "gyroscopic": None if g is None else {
                "entries": g.entries, "status": g.status, "power": text_of(g.power),
                "power_latex": pr(g.power), "message": g.message,
                "corrections": {k: text_of(v) for k, v in g.corrections.items()}}}


def render_json(rep: Report) -> str:
    """:func:`to_json` as one line of JSON."""
    return json.dumps(to_json(rep), ensure_ascii=False)


def render_markdown(rep: Report, heading: str = "##") -> str:
    """A report page section: a table of the entries, then the wrong ones in detail."""
    pr = LatexPrinter(None)
    n_ok = sum(r.ok for r in rep.results)
    title = rep.file_title or rep.title
    out = [f"{heading} {title}", "",
           f"`anadyn audit {rep.robot} {rep.file}`: {len(rep.results)} entries, {n_ok} right, "
           f"{len(rep.results) - n_ok} wrong.", "",
           "| entry | in the paper | printed | verdict | derived (anadyn) |",
           "|---|---|---|---|---|"]
    for r in rep.results:
        e = r.entry
        verdict = "right" if r.ok else f"**wrong**: derived − printed = ${pr(r.diff)}$"
        der = "" if r.corrected is None else f"${pr(r.corrected)}$"
        out.append(f"| ${e.latex}$ | {_md(e.source)} | `{_md(e.text)}` | {verdict} | {der} |")
    out.append("")
    bad = [r for r in rep.results if not r.ok]
    if bad:
        out.append("Wrong entries:")
        out.append("")
        for r in bad:
            e = r.entry
            line = f"* ${e.latex}$ ({_md(e.source) or 'entry ' + str(e.position)}): {r.message}."
            if r.corrected is not None and e.kind != "g":
                line += f" Correct: ${e.latex} = {pr(r.corrected)}$."
            if e.note:
                line += f" {_md(e.note)}"
            out.append(line)
        out.append("")
    notes = [r for r in rep.results if r.ok and r.entry.note]
    if notes:
        out.append("Notes:")
        out.append("")
        out += [f"* ${r.entry.latex}$: {_md(r.entry.note)}" for r in notes]
        out.append("")
    g = rep.gyro
    if g is not None:
        if g.status == "right":
            out.append(f"Gyroscopic forces ({', '.join(g.entries)}): their power "
                       "$\\sum_j g_j \\dot q_j$ is identically zero — a valid split.")
        else:
            out.append(f"Gyroscopic forces ({', '.join(g.entries)}): their power is **not** "
                       f"zero: $\\sum_j g_j \\dot q_j = {pr(g.power)}$.")
            for k, v in g.corrections.items():
                j = k.split("_")[1]
                out.append(f"With the correction of $h_{{{j}}}$ the gyroscopic force "
                           f"$g_{{{j}}} = {pr(v)}$ makes the power zero.")
        for r in rep.results:
            if r.entry.kind == "g":
                out.append(f"* ${r.entry.latex}$: " + "; ".join(_md(d) for d in r.details) + ".")
        out.append("")
    return "\n".join(out) + "\n"


def _md(s: str) -> str:
    """Text for a Markdown table cell (``|`` escaped)."""
    return str(s).replace("|", "\\|")
