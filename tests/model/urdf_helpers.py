"""Pinocchio on the same URDF: the independent reference for the URDF importer's tests."""
from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np

from anadyn.verify.checks import random_states, rel_error

DATA = Path(__file__).resolve().parent / "data"


def erd_robots_dir() -> Path | None:
    """The robots/ folder of the example-robot-data package, or None when it is absent."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    p = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    return p if p.is_dir() else None


class PinChain:
    """Pinocchio's model of the URDF, reduced to the chain of ``joint_names`` (other joints held
    at their neutral position, as the importer does), with gravity ``g``."""

    def __init__(self, urdf: str | Path, joint_names, gravity=(0.0, 0.0, -9.81), text=None):
        import pinocchio as pin

        self.pin = pin
        full = pin.buildModelFromXML(text) if text is not None else \
            pin.buildModelFromUrdf(str(urdf))
        ids = [full.getJointId(n) for n in joint_names]
        lock = [j for j in range(1, full.njoints) if j not in ids]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        assert list(self.model.names)[1:] == list(joint_names)
        self.model.gravity.linear = np.asarray(gravity, dtype=float)
        self.data = self.model.createData()

    def config(self, q) -> np.ndarray:
        """Pinocchio's configuration of joint angles/positions q (cos, sin for continuous)."""
        m = self.model
        out = self.pin.neutral(m)
        for k in range(1, m.njoints):
            j = m.joints[k]
            if j.nq == 2:
                out[j.idx_q:j.idx_q + 2] = [np.cos(q[k - 1]), np.sin(q[k - 1])]
            else:
                out[j.idx_q] = q[k - 1]
        return out

    def tau(self, q, dq, ddq):
        return np.array(self.pin.rnea(self.model, self.data, self.config(q), np.asarray(dq, float),
                                      np.asarray(ddq, float)))

    def H(self, q):
        H = np.array(self.pin.crba(self.model, self.data, self.config(q)))
        return np.triu(H) + np.triu(H, 1).T

    def G(self, q):
        return np.array(self.pin.computeGeneralizedGravity(self.model, self.data, self.config(q)))

    def h(self, q, dq):
        return np.array(self.pin.nonLinearEffects(self.model, self.data, self.config(q),
                                                  np.asarray(dq, float))) - self.G(q)


# the suite's relative error and random states are the verifier's own
rel = rel_error
states = random_states


def derived_functions(dyn):
    """tau, H, h, G of a derivation, as NumPy functions (only those four are compiled)."""
    from anadyn.dynamics.functions import standard_functions
    from anadyn.codegen.numpy_backend import load_module, render

    p = np.array([dyn.model.parameter_values()[str(s)] for s in dyn.params], dtype=float)
    fns = [f for f in standard_functions(dyn) if f.name in ("tau", "H", "h", "G")]
    mod = load_module(render(dyn, fns, title=dyn.model.title, p_default=p),
                      "anadyn_test_" + dyn.model.name.replace("-", "_"))
    return (lambda q, dq, ddq: mod.tau(q, dq, ddq, p), lambda q: mod.H(q, p),
            lambda q, dq: mod.h(q, dq, p), lambda q: mod.G(q, p))


def compare_derived(model, pc: PinChain, n_states: int = 50, seed: int = 0) -> dict:
    """Worst relative errors of the derived tau, H, h, G against Pinocchio at random states."""
    from anadyn import derive

    tau, H, h, G = derived_functions(derive(model))
    q, dq, ddq = states(model.N, n_states, seed)
    p_tau = np.array([pc.tau(*s) for s in zip(q, dq, ddq)])
    p_H = np.array([pc.H(x) for x in q])
    p_h = np.array([pc.h(x, v) for x, v in zip(q, dq)])
    p_G = np.array([pc.G(x) for x in q])
    s_h = np.abs(p_H).max() * np.abs(dq).max() ** 2      # natural scales where h or G may vanish
    s_tau = np.abs(p_tau).max()
    return {"tau": rel(tau(q, dq, ddq), p_tau), "H": rel(H(q), p_H),
            "h": rel(h(q, dq), p_h, s_h), "G": rel(G(q), p_G, s_tau)}
