"""The immutable robot model.

A :class:`Model` is what every later stage reads; it never changes after loading.  Conventions
(DESIGN.md): SI units; every body frame is parallel to the base frame at q = 0; joint j leads
from body j−1 into body j; its axis a_j is a constant unit vector of frame j−1 (equal to its
components in frame j); the inertia tensor of body i is taken about its pole O_i in frame i and
stored as the physical tensor, whose off-diagonal entries are −I^{xy}, −I^{xz}, −I^{yz} with the
paper's products of inertia.  The mass centre enters only through the first mass moment
``first_moment`` = m_oi·O_iC_i = m_ci·c_i (frame i), which is all the dynamics need.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np
import symengine as se

from anadyn.errors import InputError
from anadyn.model.joints import JointType

Vec3 = tuple[se.Basic, se.Basic, se.Basic]
Mat3 = tuple[Vec3, Vec3, Vec3]


@dataclass(frozen=True)
class Joint:
    """Joint j: its type, unit axis a_j (frame j−1) and, for a screw pair, the pitch h."""

    type: JointType
    axis: Vec3
    pitch: se.Basic | None = None
    name: str = ""

    @property
    def rho(self) -> se.Basic:
        """ρ_j with R_j = offset_j + ρ_j q_j a_j (0 revolute, 1 prismatic, h/2π helical)."""
        return self.type.rho(self.pitch)


@dataclass(frozen=True)
class Body:
    """Body i with the joint that leads into it."""

    name: str
    joint: Joint
    offset: Vec3            # constant part of R_i = O_{i-1}O_i, frame i−1
    mass: se.Basic          # m_oi
    first_moment: Vec3      # m_oi · O_iC_i  (= m_ci c_i), frame i
    inertia: Mat3           # tensor about O_i, frame i (off-diagonals −I^{xy}, …)


@dataclass(frozen=True)
class Model:
    """A serial chain of bodies 1..N on a fixed base 0."""

    name: str
    title: str
    bodies: tuple[Body, ...]
    gravity: Vec3                      # the vector g (m/s²), base frame
    defaults: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    source: str = "<model>"

    @property
    def N(self) -> int:
        return len(self.bodies)

    @property
    def parameters(self) -> tuple[se.Symbol, ...]:
        """Every free symbol of the model, sorted by name (the order of ``p[]`` in generated code)."""
        syms: set = set()
        for b in self.bodies:
            for e in (*b.joint.axis, b.joint.pitch or se.Integer(0), *b.offset, b.mass,
                      *b.first_moment, *(x for row in b.inertia for x in row)):
                syms |= se.sympify(e).free_symbols
        for e in self.gravity:
            syms |= se.sympify(e).free_symbols
        return tuple(sorted(syms, key=lambda s: str(s)))

    def parameter_values(self, values: Mapping[str, float] | None = None) -> dict[str, float]:
        """Numeric values of every parameter: the model's defaults overridden by ``values``.

        Raises InputError naming a value given for a name that is not a parameter of the model
        (a misspelling), or the first parameter left without a value.
        """
        known = {str(s) for s in self.parameters}
        unknown = sorted(k for k in (values or {}) if k not in known)
        if unknown:
            raise InputError(
                f"'{unknown[0]}' is not a parameter of {self.name} (its parameters: "
                f"{', '.join(sorted(known)) or 'none'})", source=self.source)
        merged = dict(self.defaults)
        merged.update(values or {})
        missing = [str(s) for s in self.parameters if str(s) not in merged]
        if missing:
            raise InputError(
                f"parameter '{missing[0]}' has no value: give it with --param {missing[0]}=VALUE"
                + (f" (also missing: {', '.join(missing[1:])})" if len(missing) > 1 else ""),
                source=self.source)
        return {str(s): float(merged[str(s)]) for s in self.parameters}

    def numeric(self, values: Mapping[str, float] | None = None) -> "NumericModel":
        """The model with every parameter replaced by a number (defaults, then ``values``)."""
        vals = self.parameter_values(values)
        sub = {se.Symbol(k): v for k, v in vals.items()}

        def num(e) -> float:
            return float(se.sympify(e).subs(sub).evalf())

        def vec(v):
            return np.array([num(x) for x in v], dtype=float)

        return NumericModel(
            name=self.name,
            types=tuple(b.joint.type.name for b in self.bodies),
            axis=np.array([vec(b.joint.axis) for b in self.bodies]).reshape(self.N, 3),
            rho=np.array([num(b.joint.rho) for b in self.bodies]),
            offset=np.array([vec(b.offset) for b in self.bodies]).reshape(self.N, 3),
            mass=np.array([num(b.mass) for b in self.bodies]),
            first_moment=np.array([vec(b.first_moment) for b in self.bodies]).reshape(self.N, 3),
            inertia=np.array([[vec(r) for r in b.inertia] for b in self.bodies]).reshape(self.N, 3, 3),
            gravity=vec(self.gravity),
        )


@dataclass(frozen=True)
class NumericModel:
    """The same chain with numbers only (arrays indexed by body, 0-based)."""

    name: str
    types: tuple[str, ...]
    axis: np.ndarray          # (N, 3) unit axes a_j, frame j−1
    rho: np.ndarray           # (N,)   R_j = offset_j + rho_j q_j a_j
    offset: np.ndarray        # (N, 3) frame j−1
    mass: np.ndarray          # (N,)
    first_moment: np.ndarray  # (N, 3) m_oi O_iC_i, frame i
    inertia: np.ndarray       # (N, 3, 3) about the pole, frame i
    gravity: np.ndarray       # (3,) base frame

    @property
    def N(self) -> int:
        return len(self.types)

    @property
    def rotates(self) -> np.ndarray:
        return np.array([t != "prismatic" for t in self.types])

    @property
    def com(self) -> np.ndarray:
        """(N, 3) pole-to-mass-centre vectors O_iC_i in frame i."""
        return self.first_moment / self.mass[:, None]

    @property
    def inertia_com(self) -> np.ndarray:
        """(N, 3, 3) inertia tensors about the mass centres, frame i (parallel-axis theorem)."""
        out = np.empty_like(self.inertia)
        for i in range(self.N):
            d = self.com[i]
            out[i] = self.inertia[i] - self.mass[i] * (d @ d * np.eye(3) - np.outer(d, d))
        return out
