import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _raise_on_floating_point_errors():
    # Overflow, invalid operations and division by zero are bugs in this code base: make them loud.
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
