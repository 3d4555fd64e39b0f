"""The fast solve of ``M(theta, q) zeta_ddot = force`` in body.py equals the dense solve with ``mass_matrix``."""
import numpy as np
import pytest

from exu_floatbeam import BeamParameters
from exu_floatbeam.model.body import make_body


@pytest.mark.parametrize("n, alpha2", [(1, 0.0025), (3, 0.0025), (2, 0.025)])
def test_accelerations_equal_the_dense_solve(n, alpha2):
    body = make_body(BeamParameters.nondimensional(alpha1=3.12, alpha2=alpha2), n)
    rng = np.random.default_rng(11 + n)
    nc = body.n_coordinates
    for _ in range(6):
        theta = rng.uniform(-7.0, 7.0)
        q = 0.05 * rng.normal(size=nc - 3)
        force = rng.normal(size=nc) * np.array([3.0, 3.0, 1.0] + [0.3] * (nc - 3))
        expected = np.linalg.solve(body.mass_matrix(theta, q), force)
        np.testing.assert_allclose(body.accelerations(theta, q, force), expected, rtol=1e-10,
                                   atol=1e-12 * np.abs(expected).max())
