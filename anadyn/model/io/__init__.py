"""Readers and writers of robot descriptions.

* :mod:`~anadyn.model.io.description` — the YAML formal description (``bodies``);
* :mod:`~anadyn.model.io.dh` — Denavit–Hartenberg tables (``dh``, standard or modified);
* :mod:`~anadyn.model.io.urdf` — one serial chain of a URDF tree (Pinocchio's parser);
* :mod:`~anadyn.model.io.export` — the writers: YAML formal description and URDF;
* :mod:`~anadyn.model.io.fields` — what they share: the error context, reading files, YAML
  text, values, vectors, axes, masses, mass centres and inertia blocks.

The readers import :mod:`~anadyn.model.io.fields` and the model layer (``model``, ``joints``,
``poses``, ``checks``), never each other.  :func:`anadyn.model.library.load_robot` (and
:func:`~anadyn.model.library.load_yaml`) pick the reader.
"""
