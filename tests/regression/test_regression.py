"""Whole arrays of the paper scenario against the stored reference (tests/regression/make_reference.py).

Tolerances per quantity: the runs use rtol 1e-8, atol 1e-10, so another
platform's round-off and BLAS may move the states by ~1e-8 relative over the
run; 1e-6 relative leaves margin while any change of the model (a sign, a
factor, a quadrature) moves these arrays far more.
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from exu_floatbeam import Solution

HERE = Path(__file__).resolve().parent
spec = importlib.util.spec_from_file_location("make_reference", HERE / "make_reference.py")
make_reference = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_reference)

TOLERANCES = {  # name: (rtol, atol)
    "head": (1e-6, 1e-8),
    "theta": (1e-6, 1e-8),
    "tracking_error": (0.0, 1e-7),
    "modal": (1e-5, 1e-9),
}


@pytest.mark.parametrize("name", sorted(make_reference.CASES))
def test_matches_stored_reference(name):
    ref = Solution.load(HERE / "data" / f"{name}.npz")
    new = make_reference.run(name)
    # the output grid i * output_step (t_end appended): the same times to round-off of t_end, on any platform
    assert new.t.shape == ref.t.shape
    np.testing.assert_allclose(new.t, ref.t, rtol=0.0, atol=1e-12 * ref.t[-1])
    for quantity, (rtol, atol) in TOLERANCES.items():
        np.testing.assert_allclose(getattr(new, quantity), getattr(ref, quantity), rtol=rtol, atol=atol,
                                   err_msg=f"{name}: {quantity}")
