# Universal Robots UR5.  Source: ROS-Industrial ur_description (ur5.urdf.xacro), as
# shipped in example-robot-data 6.0.0: the DH lengths and link masses published by
# Universal Robots ("Parameters for calculations of kinematics and dynamics"), link
# inertias of uniform cylinders.  Chain: world -> tool0 (ee_link and the flange frame
# tool0 are massless frames fixed to wrist_3_link; tool0 is the tip frame); gravity
# -9.81 along z (ROS).
#
# Converted by anadyn from robots/sources/ur5.urdf (URDF import --tip tool0, then YAML
# export): every body frame parallel to the base frame at q = 0, inertia about the
# mass centre.  Do not edit by hand: edit the source and run
# python -m anadyn.model.arms.
name: ur5
title: 'Universal Robots UR5 (ROS-Industrial ur_description)'
gravity: {axis: -z, value: 9.81}
tool: {offset: [0, 0.0823, 0], rpy: [pi/2, 0, pi]}
bodies:
  - name: shoulder_link
    joint: {type: revolute, axis: z, name: shoulder_pan_joint, limits: {q: [-6.28318530718, 6.28318530718], dq: 3.15}}
    offset: [0, 0, 0.089159]
    mass: 3.7
    inertia: {xx: 0.010267495893, yy: 0.010267495893, zz: 0.00666, at: com}
  - name: upper_arm_link
    joint: {type: revolute, axis: y, name: shoulder_lift_joint, limits: {q: [-6.28318530718, 6.28318530718], dq: 3.15}}
    offset: [0, 0.13585, 0]
    mass: 8.393
    com: [0.28, 0, 0]
    inertia: {xx: 0.0151074, yy: 0.22689067591, zz: 0.22689067591, at: com}
  - name: forearm_link
    joint: {type: revolute, axis: y, name: elbow_joint, limits: {q: [-3.14159265359, 3.14159265359], dq: 3.15}}
    offset: [0.425, -0.1197, 0]
    mass: 2.275
    com: [0.25, 0, 0]
    inertia: {xx: 0.004095, yy: 0.049443313556, zz: 0.049443313556, at: com}
  - name: wrist_1_link
    joint: {type: revolute, axis: y, name: wrist_1_joint, limits: {q: [-6.28318530718, 6.28318530718], dq: 3.2}}
    offset: [0.39225, 0, 0]
    mass: 1.219
    inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, at: com}
  - name: wrist_2_link
    joint: {type: revolute, axis: -z, name: wrist_2_joint, limits: {q: [-6.28318530718, 6.28318530718], dq: 3.2}}
    offset: [0, 0.093, 0]
    mass: 1.219
    inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, at: com}
  - name: wrist_3_link
    joint: {type: revolute, axis: y, name: wrist_3_joint, limits: {q: [-6.28318530718, 6.28318530718], dq: 3.2}}
    offset: [0, 0, -0.09465]
    mass: 0.1879
    inertia: {xx: 0.0171364731454, yy: 0.0171364731454, zz: 0.033822, at: com}
