"""The episode record checks its shapes."""

import numpy as np
import pytest
from synthetic_records import N, make_record


def test_records_check_their_shapes():
    with pytest.raises(ValueError, match="q must have shape"):
        make_record(q=np.zeros((N, 2, 2)))
