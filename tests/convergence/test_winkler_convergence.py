"""The reduced body on the contact layer (a Winkler foundation) under a point load converges to the Timoshenko
boundary-value solution as n grows (validation/contact_winkler.py): slowly with the smooth free-free modes
(the deflection has a kink under the load), faster with the attachment fields of a load at the middle
(Attachment(points=(0.5,)))."""
import numpy as np
import pytest

import exu_floatbeam as fb


@pytest.mark.parametrize("attachment, band", [(False, (-1.4, -0.6)), (True, (-3.2, -1.8))])
def test_point_load_on_the_contact_layer_converges_to_the_timoshenko_solution(load_script, attachment, band):
    mod = load_script("validation", "contact_winkler")
    exact = mod.timoshenko(fb.paper_beam(), mod.X_PROBE)
    ns = np.array([4, 8, 16])
    errors = [np.abs(mod.static_axis(n, 0.0, attachment) - mod.static_axis(n, mod.P, attachment) - exact).max()
              for n in ns]
    order = np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert band[0] < order < band[1], (order, errors)
