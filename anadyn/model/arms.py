"""The built-in arms that are converted from URDF sources (``robots/sources/*.urdf``).

``ur5``, ``panda`` and ``iiwa14`` are published as URDF (vendor or research data); their
formal descriptions ``robots/<name>.yaml`` are written once by anadyn's URDF importer and YAML
exporter from the source files kept beside them, and a test checks that they stay identical to
what :func:`arm_yaml` writes.  After editing a source, regenerate with::

    python -m anadyn.model.arms          # rewrites robots/ur5.yaml, panda.yaml, iiwa14.yaml

(``puma560``, ``stanford`` and ``rx90`` are DH tables, read directly by :mod:`anadyn.model.io.dh`.)
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

SOURCES_DIR = Path(__file__).resolve().parent / "robots" / "sources"

#: name → (source file, chain options, title, citation for the header)
ARMS = {
    "ur5": ("ur5.urdf", {"tip": "tool0"}, "Universal Robots UR5 (ROS-Industrial ur_description)",
            "Universal Robots UR5.  Source: ROS-Industrial ur_description (ur5.urdf.xacro), as\n"
            "shipped in example-robot-data 6.0.0: the DH lengths and link masses published by\n"
            "Universal Robots (\"Parameters for calculations of kinematics and dynamics\"), link\n"
            "inertias of uniform cylinders.  Chain: world -> tool0 (ee_link and the flange frame\n"
            "tool0 are massless frames fixed to wrist_3_link; tool0 is the tip frame); gravity\n"
            "-9.81 along z (ROS)."),
    "panda": ("panda.urdf", {"tip": "panda_hand"},
              "Franka Emika Panda with hand (Gaz et al. 2019 identified inertial parameters)",
              "Franka Emika Panda.  Source: franka_ros franka_description (panda.urdf.xacro), as\n"
              "shipped in example-robot-data 6.0.0; link inertial parameters identified by\n"
              "C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, \"Dynamic\n"
              "identification of the Franka Emika Panda robot with retrieval of feasible\n"
              "parameters using penalty-based optimization\", IEEE RA-L 4(4):4147-4154, 2019.\n"
              "Chain: panda_link0 -> panda_hand (the tip frame); link8 and the hand are fixed to\n"
              "link 7, the two"
              " fingers are held closed (finger joints at 0) and merged into it; gravity\n"
              "-9.81 along z."),
    "iiwa14": ("iiwa14.urdf", {"tip": "iiwa_link_ee"}, "KUKA LBR iiwa 14 R820 (Drake model)",
               "KUKA LBR iiwa 14 R820.  Source: Drake's model (RobotLocomotion/drake,\n"
               "manipulation/models/iiwa_description/urdf/iiwa14_no_collision.urdf; masses, mass\n"
               "centres and inertias from the iiwa_stack / KUKA CAD estimates as tuned there).\n"
               "Chain: iiwa_link_0 -> iiwa_link_ee (a massless flange frame fixed to\n"
               "iiwa_link_7, the tip frame); gravity -9.81 along z."),
}


def arm_model(name: str):
    """The Model of built-in arm ``name`` converted from its URDF source."""
    from anadyn.model.io.urdf import load_urdf

    src, opts, title, _ = ARMS[name]
    model = load_urdf(SOURCES_DIR / src, source=f"robots/sources/{src}", **opts)
    return dataclasses.replace(model, name=name, title=title)


def arm_yaml(name: str) -> str:
    """The text of ``robots/<name>.yaml``: the citation header and the converted description."""
    from anadyn.model.io.export import model_to_yaml

    src, opts, title, cite = ARMS[name]
    chain = "".join(f" --{k} {v}" for k, v in opts.items())
    header = (cite + "\n\n"
              f"Converted by anadyn from robots/sources/{src} (URDF import{chain}, then YAML\n"
              "export): every body frame parallel to the base frame at q = 0, inertia about the\n"
              "mass centre.  Do not edit by hand: edit the source and run\n"
              "python -m anadyn.model.arms.")
    return model_to_yaml(arm_model(name), header=header)


def main() -> None:
    """Write robots/<name>.yaml of every arm of :data:`ARMS` (regenerates the built-ins)."""
    robots = Path(__file__).resolve().parent / "robots"
    for name in ARMS:
        (robots / f"{name}.yaml").write_text(arm_yaml(name), encoding="utf-8")
        print(f"wrote robots/{name}.yaml")


if __name__ == "__main__":
    main()
