"""The shared argument readers (anadyn.cli.args): one-line InputErrors naming the option."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from anadyn import load
from anadyn.cli import args
from anadyn.errors import InputError
from anadyn.numeric import reference as ref
from tests.cli import run


def test_vector():
    assert args.vector("1, 2,3.5", 3, "--q") == [1.0, 2.0, 3.5]
    assert args.vector(None, 2, "--dq") == [0.0, 0.0]
    for text, needle in (("1,2", "--q expects 3"), ("1,x,3", "'x' is not a number"),
                         ("1,inf,3", "not a finite number"), ("1,nan,2", "not a finite")):
        with pytest.raises(InputError, match=needle):
            args.vector(text, 3, "--q")


def test_per_joint_and_positive():
    assert args.per_joint("0.2", 3, "--amplitude", []) == [0.2] * 3
    assert args.per_joint(None, 2, "--amplitude", [1, 2]) == [1.0, 2.0]
    assert args.per_joint("1,2,3", 3, "--gain-a", []) == [1.0, 2.0, 3.0]
    assert args.positive(2.5, "--omega") == 2.5
    for x in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(InputError, match="--omega must be a positive number"):
            args.positive(x, "--omega")
    with pytest.raises(InputError, match="--states must be at least 1, got 0"):
        args.at_least(0, 1, "--states")


def test_params():
    m = load("telegin-fig3")
    assert args.params(m, ["mo4=3.5", "mo4 = 2*2"]) == {"mo4": 4.0}
    with pytest.raises(InputError, match="expects NAME=VALUE"):
        args.params(m, ["mo4"])
    with pytest.raises(InputError, match="no parameter 'nosuch'"):
        args.params(m, ["nosuch=1"])
    with pytest.raises(InputError, match="not a number"):
        args.params(m, ["mo4=l1"])
    with pytest.raises(InputError, match=r"--model-param mo4: '1e308\*10' is not a finite"):
        args.params(m, ["mo4=1e308*10"], "--model-param")


def test_use_cache():
    assert args.use_cache(None, False) is True              # the store is on by default
    assert args.use_cache(None, False, default=False) is False
    assert args.use_cache("dir", False) is True
    assert args.use_cache(None, True, default=True) is False
    with pytest.raises(InputError, match="contradict"):
        args.use_cache("dir", True)


def test_strict_json_and_non_finite_names():
    out = {"H": [[1.0, math.inf], [0.0, 2.0]], "tau": [math.nan, 1.0], "robot": "x", "n": 3}
    assert args.non_finite(out) == ["H[1][2]", "tau[1]"]
    text = args.json_text(out)
    assert "Infinity" not in text and "NaN" not in text
    assert json.loads(text) == {"H": [[1.0, None], [0.0, 2.0]], "tau": [None, 1.0],
                                "robot": "x", "n": 3}
    msg = args.not_finite_message([f"x[{i}]" for i in range(1, 9)], "hint")
    assert msg == "not finite (overflow): x[1], x[2], x[3], x[4], x[5], x[6] and 2 more; hint"


def test_output_paths(tmp_path):
    assert args.output_file(tmp_path / "a.py", "--python") == tmp_path / "a.py"
    with pytest.raises(InputError, match="--python .*the folder .* does not exist"):
        args.output_file(tmp_path / "no" / "a.py", "--python")
    with pytest.raises(InputError, match="is a folder"):
        args.output_file(tmp_path, "--latex")
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="--c .*exists and is not a folder"):
        args.output_folder(tmp_path / "f", "--c")


DATA = Path(__file__).parent.parent / "model" / "data"


def test_urdf_chain_options_and_float_model_verifies():
    """A URDF with rotations that are not multiples of 90°: the symbolic proofs accept rounding
    residues only; --tip chooses the chain of a tree; --gravity replaces URDF's default."""
    rc, out, err = run("verify", DATA / "chain_fixed_rpy.urdf", "--states", "10")
    assert rc == 0, out + err
    from anadyn.model.library import load_robot

    N = load_robot(str(DATA / "branching.urdf"), tip="finger_a").N
    rc, out, err = run("eval", DATA / "branching.urdf", "--tip", "finger_a", "--q",
                       ",".join(["0.2"] * N), "--gravity", "0,0,-1.62", "--json")
    assert rc == 0, err
    nm = load_robot(str(DATA / "branching.urdf"), tip="finger_a", gravity="0,0,-1.62").numeric()
    assert np.allclose(json.loads(out)["G"], ref.gravity_forces(nm, np.full(N, 0.2)),
                       rtol=1e-12, atol=1e-12)
    rc, _, err = run("derive", DATA / "branching.urdf")
    assert rc == 2 and "--tip" in err and "Traceback" not in err
