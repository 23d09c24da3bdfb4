import pytest

from tests.conftest import derived


@pytest.fixture(scope="module")
def fig1():
    return derived("telegin-fig1")


@pytest.fixture(scope="module")
def fig2():
    return derived("telegin-fig2")
