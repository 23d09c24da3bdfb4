"""The gyroscopic forces of an audit file are judged as a set: zero power, not equality."""
from anadyn.audit import audit

from .helpers import write


def test_gyroscopic_set(fig1, tmp_path):
    ok = audit(fig1, write(tmp_path, """
entries:
  - g_3: (I_56^a*c_5*dq3 - I_6^y*dq6)*s_5*dq5
  - g_5: (I_6^y*dq6 - I_56^a*c_5*dq3)*s_5*dq3
  - h_5: g_5
"""))
    assert ok.ok and ok.gyro.status == "right"
    bad = audit(fig1, write(tmp_path, """
entries:
  - g_3: (I_56^a*c_5*dq3 - I_6^y*dq6)*s_5*dq5
  - g_5: (I_6^y*dq6 - I_5^a*c_5*dq3)*s_5*dq3
  - h_5: g_5
"""))
    assert bad.gyro.status == "wrong" and "g_5" in bad.gyro.corrections
    assert [r.entry.label for r in bad.results if not r.ok] == ["g_5", "h_5"]


def test_a_gyroscopic_force_must_be_quadratic_in_the_velocities(fig1, tmp_path):
    # zero power (g_3 dq3 + g_5 dq5 = 0), but g_3 is linear in the velocities
    rep = audit(fig1, write(tmp_path, """
entries:
  - g_3: I_6^y*dq5
  - g_5: -I_6^y*dq3
"""))
    assert rep.gyro.status == "right"
    bad = [r for r in rep.results if not r.ok]
    assert [r.entry.label for r in bad] == ["g_3", "g_5"]
    assert all("quadratic" in r.message for r in bad)
