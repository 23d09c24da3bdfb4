"""`anadyn verify`: the tables, --json, and exit status 1 on a failed check."""
import json
import math

from anadyn.cli import main
from tests.cli import run


def test_verify_passes():
    rc, out, err = run("verify", "telegin-fig2", "--states", "20")
    assert rc == 0, out + err
    assert "verification passed" in out


def test_verify_failure_exits_nonzero(monkeypatch, capsys):
    """A failed check makes `verify` exit 1 (in-process, with one check forced to fail)."""
    import anadyn.cli as cli
    import anadyn.verify.checks as checks

    orig = checks.numeric_checks

    def failing(*a, **k):
        out = orig(*a, **k)
        out[0].error = 1.0
        return out

    monkeypatch.setattr(checks, "numeric_checks", failing)
    assert cli.main(["verify", "telegin-fig3", "--states", "5"]) == 1
    assert "verification FAILED" in capsys.readouterr().out


def test_verify_json_passes():
    rc, out, err = run("verify", "telegin-fig3", "--states", "5", "--seed", "3", "--json")
    assert rc == 0, err
    res = json.loads(out)
    assert res["robot"] == "telegin-fig3" and res["states"] == 5 and res["seed"] == 3
    assert res["ok"] is True and res["proofs"] and res["checks"]
    assert set(res["proofs"][0]) == {"name", "items", "status", "ok", "detail"}
    assert set(res["checks"][0]) == {"name", "error", "tol", "ok", "detail"}
    assert all(p["ok"] and p["status"] in ("proved", "skipped") for p in res["proofs"])
    assert all(c["ok"] and 0 <= c["error"] <= c["tol"] for c in res["checks"])
    names = {c["name"] for c in res["checks"]}
    assert {"J dq = tip velocity (recursion)", "J = Pinocchio getFrameJacobian",
            "dtau/dq = finite differences", "dtau/dq = Pinocchio",
            "Hinv = Pinocchio Minv"} <= names


def test_verify_json_of_a_broken_case(monkeypatch, capsys):
    """One check made to fail with a NaN error: exit 1, ok false, strict JSON (null)."""
    import anadyn.verify.checks as checks

    orig = checks.numeric_checks

    def broken(*a, **k):
        out = orig(*a, **k)
        out[1].error = math.nan
        return out

    monkeypatch.setattr(checks, "numeric_checks", broken)
    assert main(["verify", "telegin-fig3", "--states", "5", "--json"]) == 1
    out = capsys.readouterr().out
    assert "NaN" not in out
    res = json.loads(out)
    assert res["ok"] is False
    bad = [c for c in res["checks"] if not c["ok"]]
    assert len(bad) == 1 and bad[0]["error"] is None
    assert all(p["ok"] for p in res["proofs"])
