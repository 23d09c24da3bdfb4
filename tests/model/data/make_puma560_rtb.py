"""Write puma560_rtb.json: Corke's Robotics Toolbox for Python, ``Puma560().rne(q, qd, qdd)`` at
10 random states (the independent computation tests/model/test_puma560_rtb.py compares
``anadyn eval puma560`` with).  Run: ``python tests/model/data/make_puma560_rtb.py`` with
``roboticstoolbox-python`` installed (1.5.0 made the stored file)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import roboticstoolbox as rtb


def main() -> None:
    robot = rtb.models.DH.Puma560()
    rng = np.random.default_rng(560)
    states = []
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 6)
        qd = rng.uniform(-2, 2, 6)
        qdd = rng.uniform(-5, 5, 6)
        tau = robot.rne(q, qd, qdd)            # gravity: the robot's default [0, 0, -9.81]
        states.append({"q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(),
                       "tau": np.asarray(tau, dtype=float).tolist()})
    out = {"source": f"roboticstoolbox-python {rtb.__version__}: "
                     "rtb.models.DH.Puma560().rne(q, qd, qdd)",
           "gravity": robot.gravity.tolist(), "states": states}
    path = Path(__file__).with_name("puma560_rtb.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
