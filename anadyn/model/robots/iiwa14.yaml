# KUKA LBR iiwa 14 R820.  Source: Drake's model (RobotLocomotion/drake,
# manipulation/models/iiwa_description/urdf/iiwa14_no_collision.urdf; masses, mass
# centres and inertias from the iiwa_stack / KUKA CAD estimates as tuned there).
# Chain: iiwa_link_0 -> iiwa_link_ee (a massless flange frame fixed to
# iiwa_link_7, the tip frame); gravity -9.81 along z.
#
# Converted by anadyn from robots/sources/iiwa14.urdf (URDF import --tip iiwa_link_ee, then YAML
# export): every body frame parallel to the base frame at q = 0, inertia about the
# mass centre.  Do not edit by hand: edit the source and run
# python -m anadyn.model.arms.
name: iiwa14
title: 'KUKA LBR iiwa 14 R820 (Drake model)'
gravity: {axis: -z, value: 9.81}
tool: {offset: [0, 0, 0.045], rpy: [0, 0, 0]}
bodies:
  - name: iiwa_link_1
    joint: {type: revolute, axis: z, name: iiwa_joint_1, limits: {q: [-2.96705972839, 2.96705972839], dq: 1.48}}
    offset: [0, 0, 0.1575]
    mass: 5.76
    com: [0, -0.03, 0.12]
    inertia: {xx: 0.033, yy: 0.0333, zz: 0.0123, at: com}
  - name: iiwa_link_2
    joint: {type: revolute, axis: y, name: iiwa_joint_2, limits: {q: [-2.09439510239, 2.09439510239], dq: 1.48}}
    offset: [0, 0, 0.2025]
    mass: 6.35
    com: [-0.0003, 0.042, 0.059]
    inertia: {xx: 0.0305, yy: 0.011, zz: 0.0304, at: com}
  - name: iiwa_link_3
    joint: {type: revolute, axis: z, name: iiwa_joint_3, limits: {q: [-2.96705972839, 2.96705972839], dq: 1.48}}
    offset: [0, 0, 0.2045]
    mass: 3.5
    com: [0, 0.03, 0.13]
    inertia: {xx: 0.025, yy: 0.0238, zz: 0.0076, at: com}
  - name: iiwa_link_4
    joint: {type: revolute, axis: -y, name: iiwa_joint_4, limits: {q: [-2.09439510239, 2.09439510239], dq: 1.48}}
    offset: [0, 0, 0.2155]
    mass: 3.5
    com: [0, -0.034, 0.067]
    inertia: {xx: 0.017, yy: 0.006, zz: 0.0164, at: com}
  - name: iiwa_link_5
    joint: {type: revolute, axis: z, name: iiwa_joint_5, limits: {q: [-2.96705972839, 2.96705972839], dq: 1.48}}
    offset: [0, 0, 0.1845]
    mass: 3.5
    com: [-0.0001, -0.021, 0.076]
    inertia: {xx: 0.01, yy: 0.0087, zz: 0.00449, at: com}
  - name: iiwa_link_6
    joint: {type: revolute, axis: y, name: iiwa_joint_6, limits: {q: [-2.09439510239, 2.09439510239], dq: 1.48}}
    offset: [0, 0, 0.2155]
    mass: 1.8
    com: [0, 0.0004, 0.0006]
    inertia: {xx: 0.0049, yy: 0.0036, zz: 0.0047, at: com}
  - name: iiwa_link_7
    joint: {type: revolute, axis: z, name: iiwa_joint_7, limits: {q: [-3.05432619099, 3.05432619099], dq: 1.48}}
    offset: [0, 0, 0.081]
    mass: 1.2
    com: [0, 0, 0.02]
    inertia: {xx: 0.001, yy: 0.001, zz: 0.001, at: com}
