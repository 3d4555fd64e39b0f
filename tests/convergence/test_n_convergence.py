"""Convergence of the quasi-static shape adaptation in the number of modes n.

The bases are hierarchical (the first n modes of n + 1), so the Galerkin
spaces are nested and the minimum total potential energy
``Pi(n) = min_q 1/2 q.(Kbar + K_b) q - f.q = -1/2 f.q*`` of the static problem
(10c) cannot increase with n. The deformation converges algebraically: free
ends force w'' -> 0 at X1 = 0, 1 in every mode, while the exact beam on the
spring bed has end boundary layers of length (EI / kappa_b2)^(1/4) ~ 0.13.
Only modes below the cut-off 1/sqrt(alpha2) are used (n <= 12 for the paper
beam); above it the w-parts of second-spectrum modes contain near-rigid
shapes and change the w-field abruptly (see README, model choices).
"""
import numpy as np

from exu_floatbeam import PaperPath, paper_scenario
from exu_floatbeam.galerkin import GalerkinModel

SUB = PaperPath()
S0 = 9.3  # on the parabola, as the Fig. 2 zoom
RIGID = np.array([*SUB.position(S0), float(SUB.angle(S0))])
X = np.linspace(0.0, 1.0, 401)


def static(n):
    model = GalerkinModel(paper_scenario(n_modes=n))
    f = model.quasi_static.static_loads(RIGID[None])[0]
    q = model.quasi_static.deformation(RIGID)
    basis = model.body.basis
    return -0.5 * f @ q, basis.w(X) @ q[n:2 * n]


def test_potential_energy_decreases_with_n_and_deformation_converges():
    ns = list(range(1, 13))
    results = {n: static(n) for n in ns}
    energy = np.array([results[n][0] for n in ns])
    assert np.all(np.diff(energy) <= 1e-15 * abs(energy[0])), np.diff(energy)
    assert energy[-1] < energy[0]  # strictly better with more modes
    ref = results[12][1]
    errors = np.array([np.sqrt(np.mean((results[n][1] - ref) ** 2)) for n in (1, 2, 3, 4)])
    order = -np.polyfit(np.log([1, 2, 3, 4]), np.log(errors), 1)[0]
    # observed ~1.9; algebraic, not spectral, because of the free-end boundary layers
    assert 1.0 <= order <= 3.5, order
    assert errors[-1] < 0.1 * errors[0]
