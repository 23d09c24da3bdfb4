"""The paper's names on a robot: direction cosines across frames and quasi-velocities."""
import pytest
import symengine as se

from anadyn.audit.notation import Notation, UnknownName
from anadyn.audit.tokens import canonical
from anadyn.verify.proofs import Prover


def test_relative_direction_cosines_and_quasi_velocities(fig1, fig2):
    nt = Notation(fig2)
    s3, c3 = nt.trig[3]
    s5, c5 = nt.trig[5]
    assert se.expand(nt.meaning(canonical("x_51^z")) + s3 * c5) == 0      # the paper's -s3 c5
    assert se.expand(nt.meaning(canonical("y_{5,1}^{z}")) - s3 * s5) == 0
    assert se.expand(nt.meaning("x51x") - c3 * c5) == 0
    # ξ_ij^η = η_j·ξ_i: the same cosine read from the other frame
    assert se.expand(nt.meaning("z15x") - nt.meaning("x51z")) == 0
    # the quasi-velocities written out equal anadyn's named ones
    n1 = Notation(fig1)
    for name in ("w5x", "w5y", "w6x", "w6y", "w6z", "dw6z"):
        d = next(d for d in fig1.defs if d.name == name)
        assert se.expand(Prover(fig1).written(d.symbol) - n1.meaning(name)) == 0, name


def test_inertial_parameters(fig1):
    nt = Notation(fig1)
    S = se.Symbol
    assert nt.meaning("I56a") == S("I5z") - S("I5y") + S("I6z") - S("I6y")
    assert nt.meaning("mc56") == S("mc5") + S("mc6")
    assert se.expand(nt.meaning("m4") - (S("mo4") + S("mo5") + S("mo6"))) == 0
    assert nt.subsystem_names()[se.expand(S("mo5") + S("mo6"))] == S("m5")


@pytest.mark.parametrize("key,why", [("x7z", "no frame 7"), ("I65y", "must go upward"),
                                     ("mo9", "no body 9")])
def test_names_without_meaning_on_the_robot(fig1, key, why):
    with pytest.raises(UnknownName, match=why):
        Notation(fig1).meaning(key)
