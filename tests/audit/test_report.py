"""The audit report as text, JSON and Markdown, and the published page of the paper's examples."""
import importlib.util
import json

from .helpers import CORRECT, ROOT, run, write


def test_cli_text_json_markdown(tmp_path):
    p = write(tmp_path, CORRECT.replace("H_55: I_56^z", "H_55: I_56^a"))
    md = tmp_path / "report.md"
    rc, out, err = run("audit", "telegin-fig1", p, "--json", "--markdown", md)
    assert rc == 1, err
    data = json.loads(out)
    assert data["wrong"] == 1 and data["right"] == 9
    e = next(x for x in data["entries"] if x["status"] == "wrong")
    assert e["entry"] == "H_55" and e["difference"] == "I56y" and e["derived_latex"] == \
        "I_{56}^{z}"
    assert "$H_{55}$" in md.read_text()
    assert sorted(x.name for x in tmp_path.iterdir()) == ["hand.yaml", "report.md"]
    rc, out, _ = run("audit", "telegin-fig1", write(tmp_path, CORRECT, "ok.yaml"))
    assert rc == 0 and "10 right, 0 wrong" in out


def test_published_report_is_reproducible():
    spec = importlib.util.spec_from_file_location("make_audit", ROOT / "docs" / "make_audit.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page = mod.build_page()
    assert (ROOT / "docs" / "telegin2022-audit.md").read_text(encoding="utf-8") == page, \
        "docs/telegin2022-audit.md is out of date: run docs/make_audit.py"
