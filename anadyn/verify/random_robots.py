"""Seeded random robots: test fixtures for the identities between independent computations.

Every number is built as an exact fraction first (Python :class:`fractions.Fraction`) so that the
model is physically valid *exactly*, not just to rounding:

* random unit axes come from the rational parametrisation of the sphere,
  (2u, 2v, 1 − u² − v²)/(1 + u² + v²), so |a| = 1 exactly;
* the inertia tensor about the mass centre is I_C = Q diag(I1, I2, I3) Qᵀ with Q the rotation of a
  rational quaternion (exactly orthogonal) and principal moments I1 = s2 + s3, I2 = s1 + s3,
  I3 = s1 + s2 from positive second moments s_k (so the triangle inequalities hold strictly);
* the tensor about the pole is I_O = I_C + m (|d|² E − d dᵀ), d = O_jC_j (parallel-axis theorem),
  and the first moment is m d.

The fractions then become ``se.Rational`` (``exact=True``, the default) or ``se.Float``.
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import symengine as se

from anadyn.model.joints import JOINT_TYPES
from anadyn.model.model import Body, Joint, Model

__all__ = ["random_model", "random_state"]

_AXES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
_G = Fraction(981, 100)


def _frac(x: float, den: int = 1000) -> Fraction:
    """x rounded to a multiple of 1/den, as an exact fraction."""
    return Fraction(int(round(float(x) * den)), den)


def _unit_vector(rng: np.random.Generator) -> tuple[Fraction, Fraction, Fraction]:
    """A random exact rational unit vector (inverse stereographic projection, random octant)."""
    u, v = _frac(rng.uniform(-1.5, 1.5), 100), _frac(rng.uniform(-1.5, 1.5), 100)
    n = 1 + u * u + v * v
    vec = [2 * u / n, 2 * v / n, (1 - u * u - v * v) / n]
    rng.shuffle(vec)              # no axis singled out
    sign = 1 if rng.random() < 0.5 else -1
    return tuple(sign * c for c in vec)  # type: ignore[return-value]


def _rotation(rng: np.random.Generator) -> list[list[Fraction]]:
    """An exactly orthogonal rational rotation matrix from a random quaternion."""
    while True:
        w, x, y, z = (_frac(c, 100) for c in rng.normal(size=4))
        n = w * w + x * x + y * y + z * z
        if n > Fraction(1, 10):
            break
    return [[(w * w + x * x - y * y - z * z) / n, 2 * (x * y - w * z) / n, 2 * (x * z + w * y) / n],
            [2 * (x * y + w * z) / n, (w * w - x * x + y * y - z * z) / n, 2 * (y * z - w * x) / n],
            [2 * (x * z - w * y) / n, 2 * (y * z + w * x) / n, (w * w - x * x - y * y + z * z) / n]]


def _inertia_about_com(rng: np.random.Generator, m: Fraction) -> list[list[Fraction]]:
    """A physically valid (positive definite, triangle inequalities) tensor about C, frame i."""
    s = [m * _frac(rng.uniform(0.002, 0.05), 10000) for _ in range(3)]   # ∫x², ∫y², ∫z² (kg m²)
    p = [s[1] + s[2], s[0] + s[2], s[0] + s[1]]
    Q = _rotation(rng)
    return [[sum(Q[a][k] * p[k] * Q[b][k] for k in range(3)) for b in range(3)] for a in range(3)]


def _axis(rng: np.random.Generator, aligned_prob: float) -> tuple[Fraction, Fraction, Fraction]:
    if rng.random() < aligned_prob:
        return tuple(Fraction(c) for c in _AXES[rng.integers(len(_AXES))])  # type: ignore
    return _unit_vector(rng)


def _vector(rng: np.random.Generator, scale: float, zero_prob: float):
    if rng.random() < zero_prob:
        return (Fraction(0),) * 3
    return tuple(_frac(c) for c in rng.normal(scale=scale, size=3))


def random_model(rng: np.random.Generator, n_bodies: int, *,
                 joint_types=("revolute", "prismatic", "helical"),
                 aligned_axes_prob: float = 0.5, name: str = "random",
                 gravity: str = "either", exact: bool = True) -> Model:
    """A random, physically valid serial chain of ``n_bodies`` bodies, numbers only.

    Joint types drawn uniformly from ``joint_types``; axes ±x/±y/±z with probability
    ``aligned_axes_prob``, otherwise random unit vectors; offsets ~ N(0, 0.3 m) per component
    (zero with probability 1/4); masses in [0.5, 5] kg; mass centres ~ N(0, 0.15 m) (at the pole
    with probability 1/8); helical pitch h ∈ ±[0.02, 0.5] m per turn; full inertia tensors
    (see the module docstring).  ``gravity``: "default" (−9.81 y), "random" (a random direction,
    9.81 m/s²) or "either" (one of the two, evenly).  ``exact`` chooses se.Rational over se.Float.
    """
    if n_bodies < 1:
        raise ValueError("a robot needs at least one body")
    num = (lambda f: se.Rational(f.numerator, f.denominator)) if exact else \
        (lambda f: se.Float(float(f)))

    def v3(v):
        return tuple(num(Fraction(c)) for c in v)

    bodies = []
    for i in range(1, n_bodies + 1):
        jt = JOINT_TYPES[joint_types[rng.integers(len(joint_types))]]
        pitch = None
        if jt.needs_pitch:
            pitch = _frac(rng.uniform(0.02, 0.5)) * (1 if rng.random() < 0.5 else -1)
        axis = _axis(rng, aligned_axes_prob)
        offset = _vector(rng, 0.3, 0.25)
        m = _frac(rng.uniform(0.5, 5.0))
        d = _vector(rng, 0.15, 0.125)
        Ic = _inertia_about_com(rng, m)
        dd = sum(c * c for c in d)
        Io = [[Ic[a][b] + m * ((dd if a == b else 0) - d[a] * d[b]) for b in range(3)]
              for a in range(3)]
        bodies.append(Body(
            name=f"body{i}",
            joint=Joint(type=jt, axis=v3(axis), pitch=None if pitch is None else num(pitch),
                        name=f"q{i}"),
            offset=v3(offset),
            mass=num(m),
            first_moment=v3(m * c for c in d),
            inertia=tuple(v3(row) for row in Io),
        ))
    if gravity == "either":
        gravity = "random" if rng.random() < 0.5 else "default"
    if gravity == "default":
        g = (Fraction(0), -_G, Fraction(0))
    elif gravity == "random":
        g = tuple(_G * c for c in _unit_vector(rng))
    else:
        raise ValueError(f"gravity must be 'default', 'random' or 'either', not {gravity!r}")
    return Model(name=name, title=f"random {n_bodies}-body robot", bodies=tuple(bodies),
                 gravity=v3(g), source=f"<{name}>")


def with_random_drives(model: Model, rng: np.random.Generator, exact: bool = True) -> Model:
    """``model`` with a random drive on every joint: armature I_a ∈ [0.01, 0.5], viscous
    friction F_v ∈ [0, 2], Coulomb friction F_c+ ∈ [0, 1.5] and, evenly, F_c− = F_c+ (symmetric)
    or F_c− ∈ [0, 1.5] (asymmetric); each of the three left out with probability 1/5."""
    import dataclasses

    num = (lambda f: se.Rational(f.numerator, f.denominator)) if exact else \
        (lambda f: se.Float(float(f)))

    def draw(lo, hi):
        return num(_frac(rng.uniform(lo, hi))) if rng.random() >= 0.2 else se.Integer(0)

    bodies = []
    for b in model.bodies:
        Ia, Fv, cp = draw(0.01, 0.5), draw(0.0, 2.0), draw(0.0, 1.5)
        cn = cp if rng.random() < 0.5 else num(_frac(rng.uniform(0.0, 1.5)))
        bodies.append(dataclasses.replace(b, joint=dataclasses.replace(
            b.joint, armature=Ia, viscous=Fv, coulomb=(cp, cn))))
    return dataclasses.replace(model, bodies=tuple(bodies))


def random_state(rng: np.random.Generator, N: int, scale: float = 1.0):
    """(q, q̇, q̈): q uniform in [−π, π), q̇ and q̈ normal with standard deviation ``scale``."""
    q = rng.uniform(-np.pi, np.pi, size=N)
    dq = rng.normal(scale=scale, size=N)
    ddq = rng.normal(scale=scale, size=N)
    return q, dq, ddq
