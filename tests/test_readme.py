"""The README's Python examples run as doctests (they are the documentation users copy)."""
import doctest
import re
import shutil
from pathlib import Path

import pytest

README = Path(__file__).parent.parent / "README.md"


def _python_blocks():
    text = README.read_text()
    return [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if ">>>" in b]


def test_the_readme_has_doctests():
    assert _python_blocks()


@pytest.mark.skipif(shutil.which("cc") is None, reason="anadyn.compile needs a C compiler")
@pytest.mark.parametrize("block", range(len(_python_blocks())))
def test_readme_examples(block):
    src = _python_blocks()[block]
    test = doctest.DocTestParser().get_doctest(src, {}, f"README.md block {block}", str(README), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    res = runner.summarize(verbose=False)
    assert res.failed == 0, f"{res.failed} of {res.attempted} README examples failed (see above)"
