"""Identification from simulated data: τ from the reference Newton–Euler (independent of the
regressor) at exciting motions (sums of sinusoids), with and without noise; the base
parameters recovered, the physical solution's pseudo-inertias PSD, the written robot's τ equal
to the prediction."""
import numpy as np
import pytest

from anadyn import load
from anadyn.errors import InputError
from anadyn.model.library import load_yaml
from anadyn.numeric.identify import (METHODS, Data, identified_yaml, identify, multisine,
                                     pseudo_inertia, read_csv, write_csv)
from anadyn.numeric.reference import rnea
from anadyn.verify.random_robots import random_model


def motion(N, S, fs, seed):
    """q = Σ_k a_jk sin(ω_jk t + φ_jk), five harmonics per joint, and its exact derivatives."""
    return multisine(N, S, fs, seed)


def simulate(model, S=300, fs=50.0, seed=1, noise=0.0):
    nm = model.numeric()
    t, q, dq, ddq = motion(model.N, S, fs, seed)
    tau = np.array([rnea(nm, *x) for x in zip(q, dq, ddq)])
    tau = tau + noise * np.random.default_rng(seed + 100).normal(size=tau.shape)
    return Data(t, q, dq, ddq, tau)


MODELS = {"telegin-fig3": load("telegin-fig3"),
          "random4": random_model(np.random.default_rng(3), 4, name="random4")}
FITS: dict = {}


def fit(name, method, noise):
    key = (name, method, noise)
    if key not in FITS:
        FITS[key] = identify(MODELS[name], simulate(MODELS[name], noise=noise), method)
    return FITS[key]


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("method", METHODS)
def test_noise_free_recovers_the_base_parameters(name, method):
    r = fit(name, method, 0.0)
    truth = r.K @ r.theta0
    assert np.max(np.abs(r.theta_base - truth)) <= 1e-8 * np.linalg.norm(truth)
    assert np.all(r.relative < 1e-8)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("method", METHODS)
def test_noisy_within_a_few_sigma(name, method):
    r = fit(name, method, 0.05)
    z = np.abs(r.theta_base - r.K @ r.theta0) / r.sigma
    assert np.max(z) < 5.0
    assert np.all(r.sigma > 0)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_physical_is_consistent_and_its_robot_predicts(name, noise):
    r = fit(name, "physical", noise)
    for j in range(MODELS[name].N):
        assert np.linalg.eigvalsh(pseudo_inertia(r.theta[10 * j:10 * j + 10])).min() >= -1e-9
    assert np.allclose(r.K @ r.theta, r.theta_base, rtol=0, atol=1e-12)
    m = load_yaml(identified_yaml(r))
    d = simulate(MODELS[name], S=40, seed=9)
    nm = m.numeric()
    tau = np.array([rnea(nm, *x) for x in zip(d.q, d.dq, d.ddq)])
    pred = r.predict(d)
    assert np.max(np.abs(tau - pred)) <= 1e-9 * np.max(np.abs(tau))


def test_wls_weights_the_noisier_joint_less():
    d = simulate(MODELS["random4"], noise=0.0)
    rng = np.random.default_rng(4)
    tau = d.tau + rng.normal(size=d.tau.shape) * np.array([0.01, 0.01, 0.01, 0.2])
    r = identify(MODELS["random4"], Data(d.t, d.q, d.dq, d.ddq, tau), "wls")
    assert r.weights[3] < r.weights[0] / 5
    s = np.array(r.info["joint_sigma"])
    assert np.allclose(s, [0.01, 0.01, 0.01, 0.2], rtol=0.5)   # joint 4 leaks into the first pass


def test_validation_and_csv_round_trip(tmp_path):
    m = MODELS["telegin-fig3"]
    d = simulate(m, noise=0.05)
    write_csv(tmp_path / "d.csv", d.t, d.q, d.dq, d.ddq, d.tau)
    back = read_csv(tmp_path / "d.csv", m.N)
    assert np.array_equal(back.tau, d.tau) and back.estimated == ()
    r = identify(m, back, "ols")
    v = r.validate(simulate(m, seed=2))            # noise-free other recording
    assert np.all(v["relative"] < 0.05)


def test_estimated_derivatives(tmp_path):
    """q only, sampled at 200 Hz: the filtered central differences are accurate enough that
    the noise-free base parameters come back within 1 % (of their norm)."""
    m = MODELS["telegin-fig3"]
    d = simulate(m, S=1000, fs=200.0)
    write_csv(tmp_path / "q.csv", d.t, d.q, None, None, d.tau)
    back = read_csv(tmp_path / "q.csv", m.N)
    assert back.estimated == ("dq", "ddq") and back.cutoff == pytest.approx(10.0)
    assert back.S == d.S - 120 and np.array_equal(back.t, d.t[60:-60])   # the ends dropped
    assert np.max(np.abs(back.ddq - d.ddq[60:-60])) < 1e-2 * np.max(np.abs(d.ddq))
    r = identify(m, back, "ols")
    truth = r.K @ r.theta0
    assert np.max(np.abs(r.theta_base - truth)) < 1e-2 * np.linalg.norm(truth)


def test_a_motion_that_does_not_excite_is_an_error():
    m = MODELS["telegin-fig3"]
    d = simulate(m)
    still = Data(d.t, d.q * 0 + 0.3, d.dq * 0, d.ddq * 0, d.tau)
    with pytest.raises(InputError, match="does not excite"):
        identify(m, still, "ols")


def test_drive_parameters_are_identified():
    """A robot with armature, viscous and asymmetric Coulomb friction on every joint: τ from the
    reference (rigid bodies + I_a q̈ + F(q̇)); the base parameters, drive columns included, come
    back noise-free, the physical solution keeps the drive coefficients non-negative, and the
    robot it writes predicts the same τ."""
    from anadyn.numeric.reference import friction_forces
    from anadyn.verify.random_robots import with_random_drives

    rng = np.random.default_rng(21)
    model = with_random_drives(random_model(rng, 3, name="driven3"), rng)
    nm = model.numeric()
    t, q, dq, ddq = motion(model.N, 300, 50.0, 4)
    tau = np.array([rnea(nm, *x) + friction_forces(nm, x[1]) for x in zip(q, dq, ddq)])
    data = Data(t, q, dq, ddq, tau)
    for method in ("ols", "physical"):
        r = identify(model, data, method)
        truth = r.K @ r.theta0
        assert np.max(np.abs(r.theta_base - truth)) <= 1e-7 * np.linalg.norm(truth), method
    from anadyn.dynamics.regressor import drive_columns

    drives = r.theta[10 * model.N:]                 # Ia, Fv and Fc (or Fc+, Fc-) per joint
    assert drives.size == len(drive_columns(model)) >= 3 * model.N
    assert np.all(drives >= -1e-9)
    m = load_yaml(identified_yaml(r))
    nm2 = m.numeric()
    d = simulate(model, S=30, seed=8)
    pred = np.array([rnea(nm2, *x) + friction_forces(nm2, x[1]) for x in zip(d.q, d.dq, d.ddq)])
    ref = np.array([rnea(nm, *x) + friction_forces(nm, x[1]) for x in zip(d.q, d.dq, d.ddq)])
    assert np.max(np.abs(pred - ref)) <= 1e-6 * np.abs(ref).max()
