"""Golden files for every backend: text (``anadyn derive``), NumPy, LaTeX and C.

The generated files of the paper's examples and of the screw-pair robot must stay byte for byte
what was accepted; ``ANADYN_UPDATE_GOLDEN=1 make test`` accepts a change (a missing golden file
fails otherwise).  They are rendered from the session's sealed derivations, so they also guard
that nothing printed depends on what was printed before in the session.
"""
from pathlib import Path

import pytest

from anadyn.codegen import c_backend, latex_backend, numpy_backend, text
from tests.conftest import check_golden, derived

GOLDEN = Path(__file__).parent / "golden"
ROBOTS = ["telegin-fig1", "telegin-fig2", "telegin-fig3", "alyushin-rrh"]


def _stem(name):
    return "anadyn_" + c_backend.c_name(name)


@pytest.mark.parametrize("name", ROBOTS)
def test_text(name):
    check_golden(GOLDEN / f"{_stem(name)}.txt", text.render(derived(name)))


@pytest.mark.parametrize("name", ROBOTS)
def test_numpy(name):
    dyn = derived(name)
    vals = dyn.model.parameter_values()
    src = numpy_backend.render(dyn, title=dyn.model.title,
                               p_default=[vals[str(s)] for s in dyn.params])
    check_golden(GOLDEN / f"{_stem(name)}.py.txt", src)


@pytest.mark.parametrize("name", ROBOTS)
def test_latex(name):
    check_golden(GOLDEN / f"{_stem(name)}.tex", latex_backend.render(derived(name)))


def test_c_with_extras():
    stem, h, c = c_backend.render(derived("alyushin-rrh"), extras=True)
    check_golden(GOLDEN / f"{stem}_extras.h", h)
    check_golden(GOLDEN / f"{stem}_extras.c", c)


def test_a_missing_golden_file_fails(tmp_path, monkeypatch):
    monkeypatch.delenv("ANADYN_UPDATE_GOLDEN", raising=False)
    with pytest.raises(AssertionError, match="missing"):
        check_golden(tmp_path / "nothing.txt", "x")
    (tmp_path / "old.txt").write_text("y")
    with pytest.raises(AssertionError, match="changed"):
        check_golden(tmp_path / "old.txt", "x")
