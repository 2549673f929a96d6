import pytest

import rockdrill as rd


@pytest.fixture(scope="session")
def reference():
    return rd.load_params("reference")


@pytest.fixture(scope="session")
def reference_run(reference):
    """The reference drill, 3 s at the default accuracy, with time series."""
    return rd.simulate(reference)
