"""`anadyn list`: the built-in robots."""
from anadyn.cli import main
from tests.cli import run


def test_list():
    rc, out, _ = run("list")
    assert rc == 0
    for name in ("telegin-fig1", "telegin-fig2", "telegin-fig3"):
        assert name in out


def test_list_matches_the_model_library(capsys):
    """`anadyn list` reads the titles itself (to stay light): the same as list_robots()."""
    from anadyn.model.library import list_robots

    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"{name:16s} {title}" for name, title in list_robots()]
