"""anadyn — closed-form equations of motion of serial manipulators.

Data flows one way: description → model → derivation → outputs::

    from anadyn import load, derive
    model = load("telegin-fig1")          # built-in name or a .yaml path
    dyn = derive(model)                   # the three forms, as named definitions
    dyn.H, dyn.h, dyn.G                   # symbolic entries (SymEngine)
"""
from anadyn.errors import AnadynError, InputError

__all__ = ["AnadynError", "InputError", "load", "derive"]
__version__ = "0.1.0"


def load(robot, **kw):
    """Load a built-in robot by name, or a description file by path."""
    from anadyn.model.library import load_robot

    return load_robot(robot, **kw)


def derive(model, **kw):
    """Derive the equations of motion of ``model`` (see :mod:`anadyn.derive`)."""
    from anadyn.derive import derive as _derive

    return _derive(model, **kw)
