"""Every basis x elastic-law combination runs in both engines and they agree (head and angle 1e-6, modal 1e-5 of
the largest peak, the cross-check bounds), on the cross-check scenarios shortened."""
import numpy as np
import pytest

import exu_floatbeam as fb

TIGHT = dict(rtol=1e-11, atol=1e-12)
COMBINATIONS = [("attachment", "linear"), ("attachment", "exact_strain"), ("free_free", "exact_strain"),
                ("krylov", "linear"), ("krylov", "exact_strain")]


def _both(scenario, tolerance=1e-11):
    a = fb.simulate(scenario)
    b = fb.simulate(scenario, "exudyn", tolerance=tolerance, closest_points="stage")
    return a, b, fb.agreement(a, b)


@pytest.mark.parametrize("basis, elastic", COMBINATIONS)
def test_frame_modal_variants_agree(basis, elastic):
    sc = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=15.0, basis=basis, elastic=elastic,
                           initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3, **TIGHT)
    # Krylov's second axial mode peaks at 8e-8: 1e-5 of it needs Exudyn's absolute tolerance at 1e-12
    a, b, agree = _both(sc, tolerance=1e-12 if basis == "krylov" else 1e-11)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    assert np.abs(a.modal).max() > 1e-4


@pytest.mark.parametrize("basis, elastic", [("free_free", "exact_strain")])
def test_section_nodal_variants_agree(basis, elastic):
    # the section PD is stiff (a pole near -1e4): a short run; the standalone side is implicit
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=1.0, output_step=0.25, basis=basis,
                           elastic=elastic, head_feedback="section", shape_feedback="nodal",
                           initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3, **TIGHT)
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", solver="DOPRI5", tolerance=1e-9, closest_points="stage")
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree


@pytest.mark.parametrize("elastic", ["linear", "exact_strain"])
def test_krylov_section_nodal_agrees(elastic):
    """The Krylov fields stiffen the section PD further (explicit Exudyn steps would have to stay near 1e-5, and
    DOPRI5 fails with exact strains): the implicit engine at a fine fixed step, against the standalone Radau run."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=0.5, output_step=0.25, basis="krylov",
                           elastic=elastic, head_feedback="section", shape_feedback="nodal",
                           initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3, **TIGHT)
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", solver="GeneralizedAlpha", implicit_step=1e-4)
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
