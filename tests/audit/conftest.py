import pytest

from anadyn import derive, load


@pytest.fixture(scope="module")
def fig1():
    return derive(load("telegin-fig1"))


@pytest.fixture(scope="module")
def fig2():
    return derive(load("telegin-fig2"))
