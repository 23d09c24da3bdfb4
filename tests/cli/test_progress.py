"""Progress on stderr (anadyn.cli.progress): --progress names the stages, --quiet silences
stderr, and stdout is byte-identical either way."""
import pytest

from anadyn.cli.progress import Progress
from tests.cli import run


def test_progress_goes_to_stderr_only():
    rc, plain, err0 = run("derive", "telegin-fig1")
    assert rc == 0 and err0 == ""                  # not a terminal: no progress by default
    rc, shown, err = run("derive", "telegin-fig1", "--progress")
    assert rc == 0 and shown == plain
    assert "anadyn: deriving telegin-fig1 …" in err.splitlines()
    assert "writing out form 1, 2, 3" in err


def test_verify_progress_names_its_stages():
    rc, plain, _ = run("verify", "alyushin-rrh", "--states", "3")
    rc2, shown, err = run("verify", "alyushin-rrh", "--states", "3", "--progress")
    assert rc == rc2 == 0 and shown == plain
    assert [ln.split(" …")[0] for ln in err.splitlines()] == [
        "anadyn: deriving alyushin-rrh", "anadyn: building the energies and joint reactions",
        "anadyn: proving the identities", "anadyn: checking at 3 random states"]


def test_quiet_prints_nothing_on_stderr(tmp_path):
    cache = tmp_path / "cache"
    rc, out1, err = run("derive", "telegin-fig1", "--cache-dir", cache)
    assert rc == 0 and "reuse:" in err                # the note that --quiet silences
    rc, out2, err = run("derive", "telegin-fig1", "--cache-dir", cache, "--quiet", "--progress")
    assert rc == 0 and err == "" and out2 == out1
    rc, out, err = run("eval", "telegin-fig1", "--q", "0,0,0.3,0.1,0.2,0.4", "-q", "--progress")
    assert rc == 0 and err == "" and out.startswith("H =")


def test_modes():
    assert Progress.of(None, quiet=True).mode == "off"
    assert Progress.of(True, quiet=True).mode == "off"
    assert Progress.of(False, quiet=False).mode == "off"
    # under pytest stderr is not a terminal
    assert Progress.of(None, quiet=False).mode == "off"
    assert Progress.of(True, quiet=False).mode == "lines"
    with pytest.raises(ValueError):
        Progress("loud")


def test_notes_and_stages(capsys):
    with Progress("lines") as p:
        with p.stage("deriving x"):
            p.note("a note")
    assert capsys.readouterr() == ("", "anadyn: deriving x …\na note\n")
    with Progress("off", quiet=True) as p:
        with p.stage("deriving x"):
            p.note("a note")
    assert capsys.readouterr() == ("", "")
