"""The C backend of the Taylor-series integrator: the series tape and the whole step loop as C.

:mod:`anadyn.numeric.taylor` compiles anadyn's named definitions into a *tape* — a list of
nodes in topological order, each one operation on truncated power series u(t₀ + τ) = Σ_k u_k τ^k.
This module prints that tape as C99 (template ``templates/c_taylor.j2``, libm only): every
assignment of the straight-line program becomes one statement per order k over the node
coefficient rows ``x[0..K]``, with its recurrence

    sum of products   w = c₀ + Σ c a b + Σ c' a'
                          w_k = c₀[k=0] + Σ c Σ_{j=0}^{k} a_j b_{k−j} + Σ c' a'_k
    sine and cosine   s = sin u, c = cos u
                          s_k = (1/k) Σ_{j=1}^{k} j u_j c_{k−j}
                          c_k = −(1/k) Σ_{j=1}^{k} j u_j s_{k−j}
    power             v = u^α
                          v_k = (1/(k u₀)) Σ_{j=0}^{k−1} (α(k−j) − j) u_{k−j} v_j

(order 0 is the plain scalar program: sin, cos, pow of the values).  Around it the same
integrator as the NumPy version: per step, q_{k+1} = q̇_k/(k+1), q̇_{k+1} = q̈_k/(k+1),
q̈_k = H₀⁻¹(r_k − Σ_{j=1}^{k} H_j q̈_{k−j}) with H₀ = L Lᵀ (Cholesky, once per step), the step
h = exp(−0.7/(K−1)) · min{(ε/‖y_{K−1}‖∞)^{1/(K−1)}, (ε/‖y_K‖∞)^{1/K}}, ε = atol + rtol‖y₀‖∞
(or a fixed step), capped at ``max_step``, the new state and the dense output at requested times
by Horner's rule — so one call integrates a whole interval.

Entry points of the generated file (the order K is a run-time argument; ``W`` is a work array of
``anadyn_taylor_work_size(K)`` doubles whose first ``n (K+1)`` hold the node coefficients,
node-major, row i = node i):

    long anadyn_taylor_work_size(int K);
    int  anadyn_taylor_coefficients(const double *y, const double *exo, int K, double *Y,
                                    double *W);
    int  anadyn_taylor_integrate(double *ty, double t1, int K, double rtol, double atol,
                                 double step, double max_step, long cap, long *taken,
                                 double *sizes, double *ends, const double *t_eval, long n_eval,
                                 long *pos, double *y_eval, double *W);

The tape is given as plain data (node tuples ``("in", label)``, ``("const", v)``,
``("sop", c₀, ((a, b, c), …))``, ``("sin", u)``, ``("cos", u)``, ``("pow", u, α)``), so this
module does not import the numeric layer.  The text is a pure function of the tape: the same
tape prints the same bytes (constants as shortest round-trip literals).
"""
from __future__ import annotations

from typing import Sequence

from anadyn.codegen.c_backend import CPrinter
from anadyn.codegen.template import render as render_template

__all__ = ["render"]

_num = CPrinter().number


def _coef(c: float, text: str, first: bool) -> str:
    """`` + c*text`` (or ``- …``, ``text`` alone for c = ±1), without the sign when first."""
    if c == 1.0:
        s, body = "+", text
    elif c == -1.0:
        s, body = "-", text
    elif c < 0:
        s, body = "-", f"{_num(-c)}*{text}"
    else:
        s, body = "+", f"{_num(c)}*{text}"
    if first:
        return body if s == "+" else f"-{body}"
    return f" {s} {body}"


def _join(parts: list[tuple[float, str]], c0: float | None) -> str:
    out = ""
    if c0 is not None and c0 != 0.0:
        out = _num(c0)
    for c, text in parts:
        out += _coef(c, text, not out)
    return out or "0.0"


def render(nodes: Sequence[tuple], one: int, *, N: int, q_in: Sequence[int],
           dq_in: Sequence[int], exo_in: Sequence[int], H: Sequence[Sequence[int]],
           r: Sequence[int], title: str = "", description: str = "") -> str:
    """The C source of the integrator over ``nodes`` (module docstring).

    ``one``: the node of the constant 1 (a term c·a·1 is linear: w_k = c a_k); ``q_in``,
    ``dq_in``: the input nodes of q_j and q̇_j; ``exo_in``: the exogenous input nodes (their
    coefficients come from the caller, ``exo`` row by row); ``H`` (N×N) and ``r`` (N): the nodes
    of H(q) and of r = Q − h − G − F.
    """
    from anadyn import __version__

    n = len(nodes)
    cos_of = {nd[1]: i for i, nd in enumerate(nodes) if nd[0] == "cos"}
    sin_of = {nd[1]: i for i, nd in enumerate(nodes) if nd[0] == "sin"}
    consts = [(i, nd[1]) for i, nd in enumerate(nodes) if nd[0] == "const"]
    X0 = lambda i: f"T[{i}*S]"                       # noqa: E731  coefficient 0 of node i
    P = lambda i: f"T + {i}*S"                       # noqa: E731  the row of node i
    zero, k_th = [], []
    done = set()
    for i, nd in enumerate(nodes):
        kind = nd[0]
        if kind in ("in", "const") or i in done:
            continue
        if kind == "sop":
            c0, terms = nd[1], nd[2]
            t0, lin, bil = [], [], []
            for a, b, c in terms:
                if b == one or a == one:
                    x = a if b == one else b
                    t0.append((c, X0(x)))
                    lin.append((c, f"T[{x}*S + k]"))
                else:
                    t0.append((c, f"{X0(a)}*{X0(b)}"))
                    bil.append((a, b, c))
            zero.append(f"T[{i}*S] = {_join(t0, c0)};")
            if len(bil) < 2:
                tk = [(c, f"sq(T + {a}*S, k)" if a == b else f"cp({P(a)}, {P(b)}, k)")
                      for a, b, c in bil]
                k_th.append(f"T[{i}*S + k] = {_join(tk + lin, None)};")
            else:
                # several Cauchy products: one loop over j, the products of a j independent
                prods = [(c, f"T[{a}*S + j]*T[{b}*S + k - j]") for a, b, c in bil]
                k_th.append(f"for (j = 0, s = 0.0; j <= k; ++j) s += {_join(prods, None)};")
                k_th.append(f"T[{i}*S + k] = {_join([(1.0, 's')] + lin, None)};")
        elif kind in ("sin", "cos"):
            u = nd[1]
            s, c = sin_of[u], cos_of[u]
            done.update((s, c))
            zero.append(f"T[{s}*S] = sin({X0(u)}); T[{c}*S] = cos({X0(u)});")
            k_th.append(f"sincos_k({P(u)}, {P(s)}, {P(c)}, k);")
        elif kind == "pow":
            u, alpha = nd[1], float(nd[2])
            if alpha == -1.0:
                v0 = f"1.0/{X0(u)}"
            elif alpha == 0.5:
                v0 = f"sqrt({X0(u)})"
            else:
                v0 = f"pow({X0(u)}, {_num(alpha)})"
            zero.append(f"T[{i}*S] = {v0};")
            k_th.append(f"pow_k({P(u)}, {P(i)}, {_num(alpha)}, k);")
        else:
            raise ValueError(f"c_taylor: unknown tape node {nd!r}")
    ints = lambda xs: ", ".join(str(int(x)) for x in xs) or "0"    # noqa: E731
    ctx = dict(version=__version__, title=title, description=description, n=n, N=N,
               n_exo=len(exo_in), n_const=len(consts),
               const_idx=ints(i for i, _ in consts),
               const_val=", ".join(_num(v) for _, v in consts) or "0.0",
               q_idx=ints(q_in), dq_idx=ints(dq_in), exo_idx=ints(exo_in),
               H_idx=ints(x for row in H for x in row), r_idx=ints(r),
               order0=zero, orderk=k_th)
    return render_template("c_taylor.j2", **ctx)
