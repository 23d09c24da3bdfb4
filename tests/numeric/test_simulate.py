"""simulate(): a Dynamics is used as it is (never derived again, nothing written into it); the
result shows itself as a summary (repr, HTML), never as its arrays."""
import dataclasses
import re
from functools import cached_property

import numpy as np
import pytest

import anadyn.derivation as derive_module
from anadyn.derivation import Dynamics
from anadyn.numeric.control import Sinusoid, Timofeev, velocity_terms
from anadyn.numeric.forward import ForwardDynamics
from anadyn.numeric.simulate import simulate
from tests.conftest import derived


@pytest.fixture(scope="module")
def fig3():
    return derived("telegin-fig3")


@pytest.fixture
def count_derive(monkeypatch):
    calls = []
    real = derive_module.derive

    def counting(*a, **k):
        calls.append(a)
        return real(*a, **k)

    monkeypatch.setattr(derive_module, "derive", counting)
    return calls


def test_a_dynamics_is_never_derived_again(fig3, count_derive):
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    for integ in ("taylor", "dop853"):
        simulate(fig3, duration=0.1, integrator=integ, samples=5)
        simulate(fig3, duration=0.1, integrator=integ, samples=5, control=Timofeev(traj))
    Timofeev(traj).bind(fig3)
    ForwardDynamics(fig3)
    assert count_derive == []
    # the counter sees the derivations there are: a Model is derived, once
    simulate(fig3.model, duration=0.1, integrator="dop853", samples=5)
    assert len(count_derive) == 1


def test_nothing_is_written_into_the_dynamics(fig3):
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    laws = [Timofeev(traj), Timofeev(traj, gyro=False)]
    for law in laws:                             # first runs: the derivation's lazy parts
        simulate(fig3, duration=0.1, integrator="dop853", samples=5, control=law)
    allowed = {f.name for f in dataclasses.fields(Dynamics)} | \
        {n for n, v in vars(Dynamics).items() if isinstance(v, cached_property)}
    assert set(fig3.__dict__) <= allowed
    before, n_defs = dict(fig3.__dict__), len(fig3.defs)
    for law in laws:
        for integ in ("taylor", "dop853"):
            simulate(fig3, duration=0.1, integrator=integ, samples=5, control=law)
    assert len(fig3.defs) == n_defs
    assert fig3.__dict__.keys() == before.keys()
    assert all(fig3.__dict__[k] is v for k, v in before.items())


def test_velocity_terms_is_a_result_the_law_keeps(fig3):
    vt = velocity_terms(fig3, gyro=False)
    assert dataclasses.is_dataclass(vt) and vt.gyro is False and len(vt.exprs) == 4
    with pytest.raises(dataclasses.FrozenInstanceError):
        vt.form = "other"
    law = Timofeev(gyro=False).bind(fig3, velocity=vt)
    assert law.velocity is vt and law.h_form == vt.form
    # a choice made for the other option is not used
    assert Timofeev(gyro=True).bind(fig3, velocity=vt).velocity.gyro is True


def _numbers(text):
    return re.findall(r"\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)


def test_free_motion_shows_a_summary(fig3):
    res = simulate(fig3, duration=0.5, integrator="dop853", q0=[0.1, 0.2, 0.3, 0.1],
                   dq0=[1, 0, -1, 0.2], samples=1001, rtol=1e-9, atol=1e-9)
    text = repr(res)
    E = res.E
    drift = np.abs(E - E[0]).max()
    assert drift > 0
    for needle in ("telegin-fig3", "dop853", "rtol 1.0e-09", r"duration\s+0.5 s",
                   rf"steps\s+{res.steps} \(", r"samples\s+1001\n",
                   re.escape(f"max |E − E0| = {drift:.3e} (relative {res.energy_drift():.2e})")):
        assert re.search(needle, text), needle
    assert "tracking" not in text
    page = res._repr_html_()
    assert "<table>" in page and f"{drift:.3e}" in page
    assert len(_numbers(text)) < 40 and len(_numbers(page)) < 40   # not the 1001 samples
    assert not hasattr(res, "_repr_latex_")
    # the robot's name is escaped
    odd = dataclasses.replace(res, robot="<arm & co>")
    assert "&lt;arm &amp; co&gt;" in odd._repr_html_() and "<arm" not in odd._repr_html_()
    assert "<arm & co>" in repr(odd)


def test_constant_drive_forces_conserve_E_minus_work(fig3):
    Q = [5.0, -3.0, 2.0, 1.0]
    res = simulate(fig3, duration=0.5, integrator="taylor", Q=Q, samples=51, rtol=1e-12,
                   atol=1e-12)
    plain = np.abs(res.E - res.E[0]).max()
    drift, rel = res.energy_error()
    assert plain > 1e-2                          # E itself changes: the drives do work Q·Δq
    assert rel < 1e-9 and drift < 1e-9 * plain
    assert "E − Q·Δq" in repr(res) and "order 20" in repr(res)


def test_controlled_run_shows_the_tracking_error(fig3):
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    res = simulate(fig3, duration=0.4, integrator="taylor", step=0.01, samples=41,
                   control=Timofeev(traj, omega=8.0, gyro=False), x0=[0.05, -0.05, 0.05, 0.01])
    ax = np.abs(res.x).max(axis=1)
    final, worst, tw = res.tracking_error()
    assert final == ax[-1] and worst == ax.max() and worst > final
    assert tw == res.t[np.argmax(ax)]
    text = repr(res)
    assert f"final max|x| = {final:.3e}, worst {worst:.3e}" in text
    assert "fixed step 0.01 s" in text and "without g" in text and "energy drift" not in text
    assert f"{worst:.3e}" in res._repr_html_()
    assert np.isnan(res.energy_drift())
