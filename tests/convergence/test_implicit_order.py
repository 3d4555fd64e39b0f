"""Convergence of the Exudyn engine's implicit path (generalized-alpha) for the stiff section head feedback.

Generalized-alpha is second order: at fixed steps h its error against a tight
standalone reference (Radau, rtol 1e-10) must fall as h^2 -- the head's
position, the body angle and the modal coordinates; the stiff pole near -1e4
of the section PD is damped (spectral radius 0.9), not resolved. The fitted
order of ``log(error)`` against ``log(h)`` must lie in [1.7, 2.4] (measured 2.0
to 2.2: the Newton tolerance is scaled with h^2, so it adds least at the finest step).
"""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.exudyn_model import simulate as exudyn_simulate


@pytest.mark.slow
def test_generalized_alpha_is_second_order_on_the_section_variant():
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=4.0, output_step=0.5, head_feedback="section",
                           shape_feedback="nodal", initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3)
    reference = fb.simulate(sc.replace(rtol=1e-10, atol=1e-12), "galerkin")
    steps = np.array([0.02, 0.01, 0.005])
    errors = {"head": [], "theta": [], "modal": []}
    for h in steps:
        sol = exudyn_simulate(sc, implicit_step=float(h))
        assert sol.info.method == "GeneralizedAlpha"
        errors["head"].append(np.linalg.norm(sol.head - reference.head, axis=1).max())
        errors["theta"].append(np.abs(sol.theta - reference.theta).max())
        errors["modal"].append(np.abs(sol.modal - reference.modal).max())
    for name, values in errors.items():
        order = np.polyfit(np.log(steps), np.log(values), 1)[0]
        assert 1.7 <= order <= 2.4, (name, values, order)
    assert errors["head"][1] < 1e-4      # at h = 0.01 (the default): measured 3.0e-5 on t in [0, 4]
