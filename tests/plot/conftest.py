"""What the figure tests share: a (sigma1, D) map by the exact method and the EBM."""

import numpy as np
import pytest

import kinkmap


@pytest.fixture(scope="module")
def two_methods():
    """A 10 x 12 (sigma1, D) map at c = 0.01 by exact and EBM (one per test module)."""
    return kinkmap.sweep(D=np.linspace(0.05, 0.95, 12), sigma1=np.geomspace(1e-4, 1, 10),
                         c=0.01, method=["exact", "ebm"])
