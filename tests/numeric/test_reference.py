"""The reference RNEA on its own: hand-checkable cases and identities it must satisfy."""
import numpy as np
import pytest
import symengine as se

from anadyn.model.joints import JOINT_TYPES
from anadyn.model.model import Body, Joint, Model
from anadyn.numeric import reference as ref
from anadyn.verify.random_robots import random_model, random_state

G0 = 9.81


def close(a, b, tol=1e-9):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(a - b).max() <= tol * max(1.0, np.abs(b).max())


def one_body(jtype, axis, *, offset=(0, 0, 0), mass=1, com=(0, 0, 0), inertia_com=None,
             pitch=None, gravity=(0, -G0, 0)):
    """A one-body model from a tensor about the mass centre (shifted here to the pole)."""
    m = float(mass)
    d = np.asarray(com, float)
    Ic = np.zeros((3, 3)) if inertia_com is None else np.asarray(inertia_com, float)
    Io = Ic + m * (d @ d * np.eye(3) - np.outer(d, d))
    F = se.Float
    body = Body(name="b1",
                joint=Joint(JOINT_TYPES[jtype], tuple(F(x) for x in axis),
                            None if pitch is None else F(pitch)),
                offset=tuple(F(x) for x in offset), mass=F(m),
                first_moment=tuple(F(m * x) for x in d),
                inertia=tuple(tuple(F(x) for x in row) for row in Io))
    return Model(name="one", title="one body", bodies=(body,),
                 gravity=tuple(F(x) for x in gravity)).numeric()


def test_single_pendulum_by_hand():
    # Revolute about z; mass centre at distance l along −y (hanging down at q = 0).
    # Right-hand rule: q > 0 swings the mass toward +x, so gravity pulls back with m g l sin q:
    # τ = (I_C + m l²) q̈ + m g l sin q.
    m, l, Izz = 2.0, 0.5, 0.03
    nm = one_body("revolute", (0, 0, 1), mass=m, com=(0, -l, 0),
                  inertia_com=np.diag([0.01, 0.02, Izz]))
    for q, dq, ddq in [(0.3, 0.0, 0.0), (0.3, 1.7, -0.4), (-2.0, -3.0, 2.5), (np.pi / 2, 0, 1)]:
        expected = (Izz + m * l * l) * ddq + m * G0 * l * np.sin(q)
        assert close(ref.rnea(nm, [q], [dq], [ddq]), [expected])
    # explicit numbers: q = π/2, q̈ = 1: τ = 0.53 + 2·9.81·0.5 = 10.34
    assert ref.rnea(nm, [np.pi / 2], [0.0], [1.0])[0] == pytest.approx(10.34, abs=1e-12)
    A, r = ref.forward_kinematics(nm, [np.pi / 2])
    assert np.allclose(A[0] @ [0, -l, 0], [l, 0, 0])     # mass centre swung to +x
    # reaction: at rest, the pivot carries the weight, F = m g up
    F, M = ref.joint_wrenches(nm, [0.0], [0.0], [0.0])
    assert np.allclose(F[0], [0, m * G0, 0]) and np.allclose(M[0], 0)
    # centripetal: at q = 0 spinning with q̇, the pivot pulls up by m l q̇² more
    F, M = ref.joint_wrenches(nm, [0.0], [2.0], [0.0])
    assert np.allclose(F[0], [0, m * G0 + m * l * 4.0, 0])


def test_prismatic_by_hand():
    # slider along x under gravity −g y: τ = m q̈ regardless of q, q̇; the reaction holds the weight
    nm = one_body("prismatic", (1, 0, 0), mass=3.0, com=(0.1, 0.2, 0.0),
                  inertia_com=np.diag([0.1, 0.2, 0.3]))
    assert close(ref.rnea(nm, [0.7], [5.0], [2.0]), [6.0])
    # vertical slider: τ = m (q̈ + g)
    nm = one_body("prismatic", (0, 1, 0), mass=3.0)
    assert close(ref.rnea(nm, [0.7], [5.0], [2.0]), [3.0 * (2.0 + G0)])


def test_helical_by_hand():
    # vertical screw along +y, pitch h: u = h q / 2π; mass centre on the axis.
    # τ = a·M + ρ a·F = I_yy q̈ + ρ m (ρ q̈ + g)
    h, m, Iyy = 0.2, 1.5, 0.04
    rho = h / (2 * np.pi)
    nm = one_body("helical", (0, 1, 0), mass=m, com=(0, 0.3, 0), pitch=h,
                  inertia_com=np.diag([0.05, Iyy, 0.05]))
    assert nm.rho[0] == pytest.approx(rho)
    for q, dq, ddq in [(0.0, 0.0, 0.0), (1.0, 2.0, 3.0), (-4.0, -1.0, 0.5)]:
        expected = Iyy * ddq + rho * m * (rho * ddq + G0)
        assert close(ref.rnea(nm, [q], [dq], [ddq]), [expected])
    A, r = ref.forward_kinematics(nm, [2 * np.pi])
    assert np.allclose(r[0], [0, h, 0]) and np.allclose(A[0], np.eye(3))   # one turn = one pitch


def test_helical_forward_kinematics():
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    nm = one_body("helical", axis, offset=(0.1, -0.2, 0.3), pitch=0.35)
    for q in (0.0, 0.4, -2.5, 7.0):
        A, r = ref.forward_kinematics(nm, [q])
        assert np.allclose(r[0], [0.1, -0.2, 0.3] + nm.rho[0] * q * axis)
        assert np.allclose(A[0] @ axis, axis)
        assert np.isclose(np.trace(A[0]), 1 + 2 * np.cos(q))
        # right-hand rule: a vector ⊥ axis turns toward axis × vector
        u = np.cross(axis, [0, 0, 1.0])
        u /= np.linalg.norm(u)
        assert np.allclose(A[0] @ u, np.cos(q) * u + np.sin(q) * np.cross(axis, u))


def test_double_pendulum_by_hand():
    # planar double pendulum about z, point masses at the ends of links of length l1, l2 hanging
    # along −y; angles relative; textbook closed form.
    m1, m2, l1, l2 = 1.3, 0.7, 0.6, 0.4
    F = se.Float
    z = se.Integer(0)
    ax = (z, z, se.Integer(1))
    b1 = Body("b1", Joint(JOINT_TYPES["revolute"], ax), (z, z, z), F(m1), (z, F(-m1 * l1), z),
              ((F(m1 * l1 ** 2), z, z), (z, z, z), (z, z, F(m1 * l1 ** 2))))
    b2 = Body("b2", Joint(JOINT_TYPES["revolute"], ax), (z, F(-l1), z), F(m2),
              (z, F(-m2 * l2), z), ((F(m2 * l2 ** 2), z, z), (z, z, z), (z, z, F(m2 * l2 ** 2))))
    nm = Model("dp", "double pendulum", (b1, b2), (z, F(-G0), z)).numeric()
    q1, q2, d1, d2, a1, a2 = 0.4, -0.9, 1.1, -0.6, 0.3, 2.0
    c2, s2 = np.cos(q2), np.sin(q2)
    H = np.array([[m1 * l1 ** 2 + m2 * (l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * c2),
                   m2 * (l2 ** 2 + l1 * l2 * c2)],
                  [m2 * (l2 ** 2 + l1 * l2 * c2), m2 * l2 ** 2]])
    h = np.array([-m2 * l1 * l2 * s2 * (2 * d1 * d2 + d2 ** 2), m2 * l1 * l2 * s2 * d1 ** 2])
    Gv = np.array([(m1 + m2) * G0 * l1 * np.sin(q1) + m2 * G0 * l2 * np.sin(q1 + q2),
                   m2 * G0 * l2 * np.sin(q1 + q2)])
    q, dq, ddq = [q1, q2], [d1, d2], [a1, a2]
    assert close(ref.mass_matrix(nm, q), H)
    assert close(ref.bias(nm, q, dq), h)
    assert close(ref.gravity_forces(nm, q), Gv)
    assert close(ref.rnea(nm, q, dq, ddq), H @ ddq + h + Gv)


ROBOTS = [(seed, 1 + seed % 8) for seed in range(16)]


@pytest.mark.parametrize("seed,n", ROBOTS)
def test_identities(seed, n):
    rng = np.random.default_rng(1000 + seed)
    nm = random_model(rng, n, exact=seed % 2 == 0).numeric()
    for _ in range(3):
        q, dq, ddq = random_state(rng, n)
        H = ref.mass_matrix(nm, q)
        h = ref.bias(nm, q, dq)
        G = ref.gravity_forces(nm, q)
        assert close(H, H.T, 1e-12)
        assert np.linalg.eigvalsh(H).min() > 0
        assert close(ref.rnea(nm, q, dq, ddq), H @ ddq + h + G)
        assert close(ref.rnea(nm, q, dq, ddq, gravity=False), H @ ddq + h)
        assert np.isclose(ref.kinetic_energy(nm, q, dq), 0.5 * dq @ H @ dq, rtol=1e-12, atol=0)
        # G = ∂E_p/∂q (central differences)
        eps = 1e-6
        dEp = [(ref.potential_energy(nm, q + eps * e) - ref.potential_energy(nm, q - eps * e))
               / (2 * eps) for e in np.eye(n)]
        assert np.allclose(dEp, G, rtol=1e-6, atol=1e-6)
        # power balance along q(t) = q + q̇ t + ½ q̈ t²: d(E_k + E_p)/dt = τ·q̇ at t = 0
        def energy(t):
            return (ref.kinetic_energy(nm, q + dq * t + 0.5 * ddq * t * t, dq + ddq * t)
                    + ref.potential_energy(nm, q + dq * t + 0.5 * ddq * t * t))
        dt = 1e-5
        power = (energy(dt) - energy(-dt)) / (2 * dt)
        tau = ref.rnea(nm, q, dq, ddq)
        assert power == pytest.approx(tau @ dq, rel=1e-6, abs=1e-6)
        # joint wrenches project on the drive
        F, M = ref.joint_wrenches(nm, q, dq, ddq)
        A, r = ref.forward_kinematics(nm, q)
        for j in range(n):
            a = (np.eye(3) if j == 0 else A[j - 1]) @ nm.axis[j]
            Q = a @ F[j] if nm.types[j] == "prismatic" else a @ M[j] + nm.rho[j] * (a @ F[j])
            assert np.isclose(Q, tau[j], rtol=1e-12, atol=1e-9)


def test_wrong_length_is_rejected():
    nm = random_model(np.random.default_rng(0), 3).numeric()
    with pytest.raises(ValueError):
        ref.rnea(nm, np.zeros(2), np.zeros(3), np.zeros(3))
