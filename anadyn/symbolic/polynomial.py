"""Polynomials in the joint velocities, written once for every stage that needs them.

``quadratic(c, v)`` is the quadratic form Σ_{(k,l)} c_kl v_k v_l over a coefficient dictionary
keyed by index pairs (form 3's c_jkl, its power-carrying and gyroscopic parts), and
``cubic(c, v)`` the cubic form Σ c_abc v_a v_b v_c (the drive power's π_abc).
"""
from __future__ import annotations

import symengine as se


def quadratic(coeffs: dict, v) -> se.Basic:
    """Σ_{(k, l)} c_kl v_k v_l (each key once: k ≤ l keys give the form-3 layout)."""
    return se.Add(*[x * v[k] * v[l] for (k, l), x in coeffs.items()])


def quadratic_rows(rows, v) -> tuple:
    """(Σ c_jkl v_k v_l for each row j) — h_j, g_j or (½Ḣq̇)_j from form 3's coefficients."""
    return tuple(quadratic(cj, v) for cj in rows)


def cubic(coeffs: dict, v) -> se.Basic:
    """Σ_{(a, b, c)} π_abc v_a v_b v_c."""
    return se.Add(*[x * v[a] * v[b] * v[c] for (a, b, c), x in coeffs.items()])
