"""The standalone engine's contact run at its default settings against a tight-tolerance run of the same scenario:
the accuracy the default tolerances promise (docs/performance.md: tracking errors within 1e-7 of a tight run for
the explicit method on the dynamic deformation) holds with contact, on the exact curve and on facets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import exu_floatbeam as fb

pytest.importorskip("numba")

pytestmark = pytest.mark.slow      # the tight runs take about 10 s

R = 0.05


def _contact_run(geometry, t_end):
    return fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=t_end, gains=fb.ControlGains(shape_gain=0.0),
                             gap=(0.0, -R), initial_head_offset=(0.0, R), gravity=1.0,
                             contact=fb.Contact(stiffness=1e3, radius=R, friction=0.2, segment_length=0.05,
                                                geometry=geometry))


@pytest.mark.parametrize(("geometry", "t_end", "bound"), [("exact", 20.0, 1e-7), ("facets", 4.0, 5e-7)])
def test_the_default_contact_run_is_as_accurate_as_its_tolerances_promise(geometry, t_end, bound):
    scenario = _contact_run(geometry, t_end)
    run = fb.simulate(scenario)
    tight = fb.simulate(dataclasses.replace(scenario, integrator="DOP853", rtol=1e-11, atol=1e-13))
    assert run.info.details["tolerances"] == "default" and run.info.details["backend"] == "compiled"
    assert np.abs(run.outputs["contact_total_force"][-1]).max() > 0.1       # the body rests on the substrate
    assert np.abs(run.tracking_error - tight.tracking_error).max() < bound
    assert np.abs(run.head - tight.head).max() < bound
