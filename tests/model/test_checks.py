"""Physical realisability: the tensor test and the check of a model with defaults and values."""
from __future__ import annotations

import numpy as np
import pytest

from anadyn.errors import InputError
from anadyn.model.checks import check_physical, realisable
from anadyn.model.io.description import model_from_dict


def one_body(**body) -> dict:
    b = {"joint": {"type": "revolute", "axis": "z"}, "mass": 2}
    b.update(body)
    return {"name": "t", "bodies": [b]}


@pytest.mark.parametrize("tensor, ok", [
    (np.diag([1.0, 1.0, 2.0]), True),            # flat lamina: equality
    (np.diag([0.0, 1.0, 1.0]), True),            # thin rod
    (np.zeros((3, 3)), True),                    # point mass
    (np.diag([1.0, 1.0, 2.1]), False),
    (np.diag([-0.1, 1.0, 1.0]), False),
    (np.array([[1.0, 0.2, 0], [0.2, 1.0, 0], [0, 0, 1.5]]), True),     # eigenvalues .8, 1.2, 1.5
    (np.array([[1.0, 0.9, 0], [0.9, 1.0, 0], [0, 0, 1.0]]), False),    # .1 + 1 < 1.9
    (np.array([[1.0, 1.5, 0], [1.5, 1.0, 0], [0, 0, 2.0]]), False),
])
def test_realisable(tensor, ok):
    assert (realisable(tensor) is None) is ok


def test_check_physical_uses_defaults_and_values():
    data = one_body(mass="m", com={"direction": "x", "distance": 0.5},
                    inertia={"xx": "A", "yy": "A", "zz": "A"})
    data["defaults"] = {"m": 1.0, "A": 1.0}
    m = model_from_dict(data, "<t>")
    check_physical(m, {"A": 0.5})             # I_C = diag(0.5, 0.25, 0.25): fine
    with pytest.raises(InputError, match="no rigid body") as info:
        check_physical(m, {"A": 0.2})         # I_C = diag(0.2, −0.05, −0.05)
    assert info.value.field == "inertia" and info.value.body == 1
    with pytest.raises(InputError, match="mass must be positive"):
        check_physical(m, {"m": -1})
