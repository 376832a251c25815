import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")


@pytest.fixture(autouse=True)
def _strict_numpy():
    # underflow is expected (exponentially small precursors); everything else is a bug
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        yield


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)
