"""The templates of the backends (``anadyn/codegen/templates/*.j2``), one Jinja2 environment.

Every backend is a printer (expressions → code text) and a template (the file around them):
:func:`render` fills a template with a context.  Undefined names are errors, nothing is
escaped (the printers produce the text), trailing newlines are kept — the same bytes each run.
"""
from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=1)
def _environment():
    import jinja2

    return jinja2.Environment(loader=jinja2.PackageLoader("anadyn.codegen", "templates"),
                              keep_trailing_newline=True, undefined=jinja2.StrictUndefined,
                              autoescape=False)


def render(template: str, /, **context) -> str:
    """The template named ``template`` filled with ``context`` (any names, ``name`` too)."""
    return _environment().get_template(template).render(**context)
