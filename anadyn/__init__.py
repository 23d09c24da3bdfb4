"""anadyn — closed-form equations of motion of serial manipulators.

Data flows one way: description → model → derivation (sealed) → outputs::

    import anadyn
    model = anadyn.load("telegin-fig1")     # built-in name or a .yaml / .urdf path
    dyn = anadyn.derive(model)              # the three forms and the programs, sealed
    dyn.H, dyn.h, dyn.G                     # symbolic entries (SymEngine)
    arm = anadyn.compile("puma560")         # the generated C, compiled and cached
    arm.tau(q, dq, ddq)                     # one state (N,) or a batch (B, N)

Importing anadyn is light: every heavy module is imported by the function that needs it.
"""
from anadyn.errors import AnadynError, InputError

__all__ = ["AnadynError", "InputError", "load", "derive", "compile", "__version__"]
__version__ = "0.2.0"


def load(robot, **kw):
    """Load a built-in robot by name, or a description file (.yaml, .urdf) by path.

    ``base``, ``tip`` (URDF: the chain) and ``gravity`` (a 3-vector) as for the command line."""
    from anadyn.model.library import load_robot

    return load_robot(robot, **kw)


def derive(model, **kw):
    """Derive the equations of motion of ``model`` — a Model, a built-in name or a path —
    sealed (see :func:`anadyn.derivation.derive`; ``cache=True`` keeps and reuses the result)."""
    from anadyn.derivation import derive as _derive

    return _derive(model, **kw)


def compile(robot, values=None, **kw):
    """The generated C of ``robot`` compiled and loaded, with ``values`` for its parameters
    (see :func:`anadyn.numeric.compiled.compile`)."""
    from anadyn.numeric.compiled import compile as _compile

    return _compile(robot, values, **kw)
