"""Plots of a simulation (matplotlib's object interface: no pyplot state, any backend).

* ``joints``  — q_j(t), with the programmed q_p,j(t) dashed under control;
* ``errors``  — tracking errors x_j = q_j − q_p,j (linear) and max_j |x_j| (log), control only;
* ``energy``  — E_k, E_p, E = E_k + E_p and, for free motion, the drift E − E(0);
* ``power``   — drive power Σ Q_j q̇_j and the rate dE/dt (equal for a correct model).
"""
from __future__ import annotations

import numpy as np


def _figure(nrows=1, height=3.6):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, height * nrows), layout="constrained")
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def _label(sim, j):
    t = sim.dyn.model.bodies[j].joint.type
    unit = t.coordinate
    return f"q{j + 1} [{unit}]"


def simulation_figures(sim) -> dict:
    """The figures of ``sim`` by name (module docstring): ``joints``, ``energy``, ``power`` and,
    under control, ``errors`` — matplotlib Figures, no pyplot state."""
    figs = {}
    title = f"{sim.robot} — {sim.integrator}" + (f" (order {sim.order})" if sim.order else "")
    fig, (ax,) = _figure()
    for j in range(sim.N):
        line, = ax.plot(sim.t, sim.q[:, j], label=_label(sim, j))
        if sim.qp is not None:
            ax.plot(sim.t, sim.qp[:, j], "--", color=line.get_color(), lw=0.9)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint coordinates")
    ax.set_title(title + (" — solid: q, dashed: programmed q_p" if sim.qp is not None else ""))
    ax.legend(fontsize="small", ncol=min(sim.N, 3))
    ax.grid(alpha=0.3)
    figs["joints"] = fig

    if sim.x is not None:
        fig, (a1, a2) = _figure(2, 3.0)
        for j in range(sim.N):
            a1.plot(sim.t, sim.x[:, j], label=f"x{j + 1}")
        a1.set_ylabel("x = q − q_p")
        a1.legend(fontsize="small", ncol=min(sim.N, 3))
        a1.grid(alpha=0.3)
        a1.set_title(f"{title} — tracking errors"
                     + ("" if sim.control.gyro else " (gyroscopic forces dropped from the law)"))
        err = np.abs(sim.x).max(axis=1)
        a2.semilogy(sim.t, np.maximum(err, 1e-17))
        a2.set_ylabel("max_j |x_j|")
        a2.set_xlabel("t [s]")
        a2.grid(alpha=0.3, which="both")
        figs["errors"] = fig

    free = sim.control is None and not np.any(sim.Q)
    fig, axes = _figure(2 if free else 1, 3.0 if free else 3.6)
    ax = axes[0]
    ax.plot(sim.t, sim.Ek, label="E_k")
    ax.plot(sim.t, sim.Ep, label="E_p")
    ax.plot(sim.t, sim.E, "k", label="E = E_k + E_p")
    ax.set_ylabel("energy [J]")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    ax.set_title(title + " — energy")
    if free:
        axes[1].plot(sim.t, sim.E - sim.E[0])
        axes[1].set_ylabel("E − E(0) [J]")
        axes[1].grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    figs["energy"] = fig

    fig, (ax,) = _figure()
    ax.plot(sim.t, sim.power, label="drive power Σ Q_j q̇_j")
    if len(sim.t) > 2:
        ax.plot(sim.t, np.gradient(sim.E, sim.t), "--", label="dE/dt (from the samples)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("power [W]")
    ax.set_title(title + " — drive power")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    figs["power"] = fig
    return figs
