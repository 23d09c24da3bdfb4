# Unimation PUMA 560, standard DH table with link masses, mass centres, inertias and drives.
#
# Source: P. I. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters
# reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613 (kinematics, and the
# inertial parameters of B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and
# inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986), exactly as in P. Corke's
# Robotics Toolbox for Python, roboticstoolbox.models.DH.Puma560 (version 1.5.0; standard DH,
# SI units): link inertias about the mass centres, motor inertias Jm, gear ratios G, motor
# viscous friction B and asymmetric Coulomb friction Tc = [Tc+, Tc-], all on the motor side
# (the `motor` field: armature G^2 Jm, viscous G^2 B, Coulomb |G| Tc+ and -|G| Tc-, as the
# toolbox's rne adds them).  `anadyn eval puma560` equals the toolbox's Puma560().rne(q, qd, qdd)
# at every state (tests/model/test_puma560_rtb.py).
#
# * d1 = 0 (the toolbox's d1 = 26.45 in = 0.672 m from the mounting surface to the shoulder
#   axis is a base offset along the first joint axis and changes no joint torque).
# * link 1: Armstrong identified only its moment about joint axis 1 (0.35 kg m^2, Iyy in frame
#   1); the toolbox gives m1 = 0 and Ixx = Izz = 0.  Here Ixx = Izz = 0.175 (a disc about the
#   axis) and m1 = 0.001 kg at the frame origin on the axis, so that the body is a rigid one:
#   link 1 turns about a fixed vertical axis, so neither value enters any joint torque (they
#   change only the base reaction).
# * link 3: the published Iyy = 0.086 with Ixx = 0.066, Izz = 0.0125 violates the triangle
#   inequality Iyy <= Ixx + Izz = 0.0785: no rigid body has it.  It is kept as published, by the
#   explicit opt-in `unrealisable` below (loading warns once on stderr).
name: puma560
title: Unimation PUMA 560 (Armstrong et al. 1986, Corke & Armstrong-Helouvry 1994)
gravity: [0, 0, -9.81]
unrealisable:
  bodies: [3]
  reason: "link 3's published Iyy = 0.086 > Ixx + Izz = 0.0785 (Armstrong, Khatib & Burdick 1986; Corke & Armstrong-Helouvry 1994; Corke's Robotics Toolbox), kept as published"
dh:
  convention: standard
  links:
    - {name: link1, type: revolute, theta: 0, d: 0, a: 0, alpha: pi/2,
       mass: 0.001, com: [0, 0, 0], inertia: {xx: 0.175, yy: 0.35, zz: 0.175},
       motor: {Jm: 200e-6, G: -62.6111, B: 1.48e-3, Tc: [0.395, -0.435]}}
    - {name: link2, type: revolute, theta: 0, d: 0, a: 0.4318, alpha: 0,
       mass: 17.4, com: [-0.3638, 0.006, 0.2275], inertia: {xx: 0.13, yy: 0.524, zz: 0.539},
       motor: {Jm: 200e-6, G: 107.815, B: 0.817e-3, Tc: [0.126, -0.071]}}
    - {name: link3, type: revolute, theta: 0, d: 0.15005, a: 0.0203, alpha: -pi/2,
       mass: 4.8, com: [-0.0203, -0.0141, 0.070], inertia: {xx: 0.066, yy: 0.086, zz: 0.0125},
       motor: {Jm: 200e-6, G: -53.7063, B: 1.38e-3, Tc: [0.132, -0.105]}}
    - {name: link4, type: revolute, theta: 0, d: 0.4318, a: 0, alpha: pi/2,
       mass: 0.82, com: [0, 0.019, 0], inertia: {xx: 1.8e-3, yy: 1.3e-3, zz: 1.8e-3},
       motor: {Jm: 33e-6, G: 76.0364, B: 71.2e-6, Tc: [11.2e-3, -16.9e-3]}}
    - {name: link5, type: revolute, theta: 0, d: 0, a: 0, alpha: -pi/2,
       mass: 0.34, com: [0, 0, 0], inertia: {xx: 0.3e-3, yy: 0.4e-3, zz: 0.3e-3},
       motor: {Jm: 33e-6, G: 71.923, B: 82.6e-6, Tc: [9.26e-3, -14.5e-3]}}
    - {name: link6, type: revolute, theta: 0, d: 0, a: 0, alpha: 0,
       mass: 0.09, com: [0, 0, 0.032], inertia: {xx: 0.15e-3, yy: 0.15e-3, zz: 0.04e-3},
       motor: {Jm: 33e-6, G: 76.686, B: 36.7e-6, Tc: [3.96e-3, -10.5e-3]}}
