"""Audit of hand-written equations: each entry of a user's file against the derivation.

``anadyn audit ROBOT FILE`` reads an audit file (:mod:`anadyn.audit.file`, which describes it),
reads each formula in the paper's notation (:mod:`anadyn.audit.tokens` for the text,
:mod:`anadyn.audit.notation` for the meanings on the robot, :mod:`anadyn.audit.formulas` for the
names of the file), checks each entry symbolically and numerically against the derivation
(:mod:`anadyn.audit.check`, the gyroscopic forces as a set in :mod:`anadyn.audit.gyro`), and
renders the report (:mod:`anadyn.audit.report`).
"""
from anadyn.audit.check import Report, audit
from anadyn.audit.report import render_json, render_markdown, render_text, to_json

__all__ = ["Report", "audit", "render_json", "render_markdown", "render_text", "to_json"]
