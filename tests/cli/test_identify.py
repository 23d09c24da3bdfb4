"""``anadyn identify``: simulated data in, the base parameters out; the written robot's τ
equals the prediction; bad data: exit 2 with one line."""
import json

import numpy as np
import pytest

from anadyn import load
from anadyn.cli import main
from anadyn.model.library import load_yaml
from anadyn.numeric.identify import write_csv
from anadyn.numeric.reference import rnea
from tests.numeric.test_identify import motion


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("identify")
    m = load("telegin-fig3")
    nm = m.numeric()
    out = {}
    for name, seed in (("data", 1), ("other", 2)):
        t, q, dq, ddq = motion(m.N, 200, 50.0, seed)
        tau = np.array([rnea(nm, *x) for x in zip(q, dq, ddq)])
        write_csv(d / f"{name}.csv", t, q, dq, ddq, tau)
        out[name] = (t, q, dq, ddq, tau)
    return d, out


def test_identify_json_out_and_validate(files, capsys):
    d, data = files
    rc = main(["identify", "telegin-fig3", str(d / "data.csv"), "--method", "ols", "--json",
               "--out", str(d / "id.yaml"), "--validate", str(d / "other.csv")])
    assert rc == 0
    r = json.loads(capsys.readouterr().out)
    for b in r["base"]:
        assert abs(b["value"] - b["file"]) <= 1e-8 * max(1.0, abs(b["file"]))
    assert max(r["validation"]["relative"]) < 1e-8
    m = load_yaml(d / "id.yaml")
    t, q, dq, ddq, tau = data["other"]
    got = np.array([rnea(m.numeric(), *x) for x in zip(q, dq, ddq)])
    assert np.max(np.abs(got - tau)) <= 1e-9 * np.max(np.abs(tau))


def test_identify_physical_text(files, capsys):
    d, _ = files
    assert main(["identify", "telegin-fig3", str(d / "data.csv")]) == 0
    out = capsys.readouterr().out
    assert "physical" in out and "condition number" in out and "mo4R" not in out


@pytest.mark.parametrize("case,match", [
    ("missing", "missing column 'tau4'"),
    ("unknown", "unknown column 'x'"),
    ("nan", "not a finite number"),
    ("few", "too few samples"),
    ("order", "not increasing"),
    ("uneven", "not uniformly sampled"),
    ("still", "does not excite"),
])
def test_bad_data_exit_2_one_line(files, tmp_path, capsys, case, match):
    d, data = files
    t, q, dq, ddq, tau = (x.copy() for x in data["data"])
    p = tmp_path / "bad.csv"
    if case == "missing":
        write_csv(p, t, q, dq, ddq, tau)
        p.write_text("\n".join(ln.rsplit(",", 1)[0] for ln in p.read_text().splitlines()))
    elif case == "unknown":
        write_csv(p, t, q, dq, ddq, tau)
        p.write_text(p.read_text().replace("tau4", "x", 1))
    elif case == "nan":
        tau[5, 1] = np.nan
        write_csv(p, t, q, dq, ddq, tau)
    elif case == "few":
        write_csv(p, t[:5], q[:5], dq[:5], ddq[:5], tau[:5])
    elif case == "order":
        t[7] = t[5]
        write_csv(p, t, q, dq, ddq, tau)
    elif case == "uneven":
        t[7] += 0.3 * (t[1] - t[0])
        write_csv(p, t, q, dq, ddq, tau)
    elif case == "still":
        write_csv(p, t, q * 0 + 0.2, dq * 0, ddq * 0, tau)
    assert main(["identify", "telegin-fig3", str(p), "--method", "ols"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and match in err, err
