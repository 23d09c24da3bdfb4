"""Reading one hand formula: the safe parser, with the formula's names given their meanings.

A formula (of an entry, or of a ``where:`` quantity) is rewritten by
:func:`anadyn.audit.tokens.translate`, parsed by :func:`anadyn.model.expr.parse_expr` (never
``eval``), and each name resolved, in this order: a ``where:`` quantity, another entry of the
file (``h_5: g_5``), a parameter of the model, the paper's notation
(:class:`anadyn.audit.notation.Notation`), one of anadyn's named definitions.  Sines and cosines
of joint angles are then written in s_j, c_j.  A quantity defined in terms of itself, an unknown
symbol or unreadable text is one InputError naming the file, the entry and the symbol.
"""
from __future__ import annotations

import symengine as se

from anadyn.audit.file import AuditFile, Entry
from anadyn.audit.notation import Notation, UnknownName, trig_to_pairs
from anadyn.audit.tokens import translate
from anadyn.errors import InputError
from anadyn.model.expr import parse_expr

MAX_LENGTH = 20000       # characters of one hand formula (after translation)


class _NameError(InputError):
    """An InputError already worded for the audit file (file, entry, symbol)."""


class Resolver:
    """Turns the hand formulas of one audit file into expressions, written out in parameters,
    q, q̇, q̈ and s_j, c_j.  ``written`` writes one of anadyn's named definitions out the same
    way (:meth:`anadyn.verify.proofs.Prover.written`)."""

    def __init__(self, notation: Notation, file: AuditFile, written):
        self.dyn, self.nt, self.src = notation.dyn, notation, file.path
        self.written = written
        self.where = file.where
        self.entry_keys = {}
        for e in file.entries:
            for k in e.keys:
                self.entry_keys.setdefault(k, e)
        self._memo: dict = {}
        self._busy: list = []
        self.refs: dict = {}              # entry position → entries it refers to
        self._defs_by_name = {d.name: d for d in self.dyn.defs}

    def formula(self, text: str, ctx: str, owner: Entry | None = None) -> se.Basic:
        """The hand formula ``text`` (of the entry ``owner``, or of a ``where:`` quantity; ``ctx``
        names it in messages) as an expression; InputError naming the file, the entry and the
        symbol for what cannot be read."""
        try:
            new, toks = translate(text)
        except ValueError as err:
            raise InputError(f"{ctx}: cannot read {text!r}: {err}", source=self.src) from None

        def names(ident):
            tok = toks.get(ident)
            if tok is None:
                raise _NameError(f"{ctx}: cannot read the name '{ident}'", source=self.src)
            return self.name(tok, ctx, owner)

        try:
            e = parse_expr(new, names=names, max_length=MAX_LENGTH)
        except _NameError:
            raise
        except InputError as err:
            msg = err.message
            for ph, tok in toks.items():
                msg = msg.replace(ph, tok.text)
            raise _NameError(f"{ctx}: {msg}", source=self.src) from None
        return trig_to_pairs(e, self.nt)

    def check_where(self) -> None:
        """Read every ``where:`` quantity, also those no entry uses (InputError if one cannot be
        read)."""
        for name, text in self.where.values():
            self.formula(text, f"where: {name}")

    def name(self, tok, ctx: str, owner: Entry | None) -> se.Basic:
        """The meaning of one name: a ``where:`` quantity, another entry, a parameter, the
        paper's notation (:class:`~anadyn.audit.notation.Notation`), an anadyn definition."""
        key = tok.key
        if key in self.where:
            name, text = self.where[key]
            return self._cached(("where", key), lambda: self.formula(
                text, f"where: {name}", owner), ctx, tok)
        if key in self.entry_keys:
            ent = self.entry_keys[key]
            if owner is not None:
                self.refs.setdefault(owner.position, []).append(ent)
            return self._cached(("entry", ent.position), lambda: self.formula(
                ent.text, f"entry '{ent.name}'", ent), ctx, tok)
        if tok.plain and tok.text in self.nt.params:
            return self.nt.params[tok.text]
        try:
            m = self.nt.meaning(key)
        except UnknownName as err:
            raise _NameError(f"{ctx}: unknown symbol '{tok.text}': {err}",
                             source=self.src) from None
        if m is not None:
            return m
        for nm in (tok.text.replace("{", "").replace("}", ""), key):
            d = self._defs_by_name.get(nm)
            if d is not None:
                return self.written(d.symbol)
        raise _NameError(f"{ctx}: unknown symbol '{tok.text}' (not a parameter of "
                         f"{self.dyn.model.name}, not in the paper's notation, not defined "
                         "under 'where:')", source=self.src)

    def _cached(self, k, make, ctx, tok):
        """``make()`` once per key; a key needed while it is being made is a cycle."""
        if k in self._memo:
            return self._memo[k]
        if k in self._busy:
            raise _NameError(f"{ctx}: '{tok.text}' is defined in terms of itself",
                             source=self.src)
        self._busy.append(k)
        try:
            v = make()
        finally:
            self._busy.pop()
        self._memo[k] = v
        return v
