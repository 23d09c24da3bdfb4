# Franka Emika Panda.  Source: franka_ros franka_description (panda.urdf.xacro), as
# shipped in example-robot-data 6.0.0; link inertial parameters identified by
# C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic
# identification of the Franka Emika Panda robot with retrieval of feasible
# parameters using penalty-based optimization", IEEE RA-L 4(4):4147-4154, 2019.
# Chain: panda_link0 -> panda_hand (the tip frame); link8 and the hand are fixed to
# link 7, the two fingers are held closed (finger joints at 0) and merged into it; gravity
# -9.81 along z.
#
# Converted by anadyn from robots/sources/panda.urdf (URDF import --tip panda_hand, then YAML
# export): every body frame parallel to the base frame at q = 0, inertia about the
# mass centre.  Do not edit by hand: edit the source and run
# python -m anadyn.model.arms.
name: panda
title: 'Franka Emika Panda with hand (Gaz et al. 2019 identified inertial parameters)'
gravity: {axis: -z, value: 9.81}
tool: {offset: [0, 0, -0.107], rpy: [pi, 0, pi/4]}
bodies:
  - name: panda_link1
    joint: {type: revolute, axis: z, name: panda_joint1, limits: {q: [-2.8973, 2.8973], dq: 2.175}}
    offset: [0, 0, 0.333]
    mass: 4.970684
    com: [0.003875, 0.002081, -0.04762]
    inertia: {xx: 0.70337, yy: 0.70661, zz: 0.009117, xy: 0.000139, xz: -0.006772, yz: -0.019169, at: com}
  - name: panda_link2
    joint: {type: revolute, axis: y, name: panda_joint2, limits: {q: [-1.7628, 1.7628], dq: 2.175}}
    mass: 0.646926
    com: [-0.003141, 0.003495, 0.02872]
    inertia: {xx: 0.007962, yy: 0.025995, zz: 0.02811, xy: -0.010254, xz: -0.003925, yz: 0.000704, at: com}
  - name: panda_link3
    joint: {type: revolute, axis: z, name: panda_joint3, limits: {q: [-2.8973, 2.8973], dq: 2.175}}
    offset: [0, 0, 0.316]
    mass: 3.228604
    com: [0.027518, 0.039252, -0.066502]
    inertia: {xx: 0.037242, yy: 0.036155, zz: 0.01083, xy: 0.004761, xz: 0.011396, yz: 0.012805, at: com}
  - name: panda_link4
    joint: {type: revolute, axis: -y, name: panda_joint4, limits: {q: [-3.0718, -0.0698], dq: 2.175}}
    offset: [0.0825, 0, 0]
    mass: 3.587895
    com: [-0.05317, -0.027454, 0.104419]
    inertia: {xx: 0.025853, yy: 0.028323, zz: 0.019552, xy: -0.001332, xz: -0.007796, yz: 0.008641, at: com}
  - name: panda_link5
    joint: {type: revolute, axis: z, name: panda_joint5, limits: {q: [-2.8973, 2.8973], dq: 2.61}}
    offset: [-0.0825, 0, 0.384]
    mass: 1.225946
    com: [-0.011953, 0.041065, -0.038437]
    inertia: {xx: 0.035549, yy: 0.029474, zz: 0.008627, xy: 0.002117, xz: 0.004037, yz: -0.000229, at: com}
  - name: panda_link6
    joint: {type: revolute, axis: -y, name: panda_joint6, limits: {q: [-0.0175, 3.7525], dq: 2.61}}
    mass: 1.666555
    com: [0.060149, 0.010517, -0.014117]
    inertia: {xx: 0.001964, yy: 0.005433, zz: 0.004354, xy: -0.001158, xz: -0.000109, yz: 0.000341, at: com}
  - name: panda_link7
    joint: {type: revolute, axis: -z, name: panda_joint7, limits: {q: [-2.8973, 2.8973], dq: 2.61}}
    offset: [0.088, 0, 0]
    mass: 1.495522
    com: [0.00172087429762866, -0.00136035441716123, -0.100485281148656]
    inertia: {xx: 0.0165298537126346, yy: 0.0141072486421618, zz: 0.00667695555664096, xy: 0.000394892297119178, xz: -0.000706695710614502, yz: 0.00105110532704671, at: com}
