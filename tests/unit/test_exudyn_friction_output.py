"""Friction in Exudyn's GeneralContact without its warning, and with the law of the model layer.

Exudyn's ``FinalizeContact`` warns ("... will not work as intended with friction!") when the friction pairings
among the spheres' materials are nonzero and a sphere sits on a position marker: such a sphere cannot roll. The
plug-in's spheres sit on the stations' position markers on purpose (friction at the axis point, the model
layer's law, no moment R F_t); they have a material of their own that does not rub itself (sphere-sphere
contact is off) and rub only the substrate's material. The runs below print no such line, friction still acts,
and the engines agree.
"""
import math

import numpy as np
import pytest

import exu_floatbeam as fb

pytest.importorskip("exudyn")

WARNING = "will not work as intended"
R = 0.05


def _incline(friction: float) -> fb.Scenario:
    a = 0.3
    line = fb.StraightLine(start=(0.0, 0.0), end=(10 * math.cos(a), -10 * math.sin(a)))
    return fb.Scenario(deformation="dynamic", n_modes=2, substrate=line, path_following=False, gravity=1.0,
                       contact=fb.Contact(stiffness=1e4, radius=R, friction=friction, damping_ratio=0.3),
                       initial_head_offset=(0.0, R - math.cos(a) / 1e4), initial_velocity=(0.1, 0.0), t_end=1.0,
                       output_step=0.25, rtol=1e-9, atol=1e-11)


@pytest.mark.slow
def test_a_contact_run_with_friction_prints_no_exudyn_warning_and_friction_acts(capfd):
    rough = fb.simulate(_incline(0.2), "exudyn", solver="DOPRI5", tolerance=1e-11, max_step=0.01)   # GeneralContact
    out = capfd.readouterr()
    assert WARNING not in out.out + out.err
    smooth = fb.simulate(_incline(0.0), "exudyn", solver="DOPRI5", tolerance=1e-11, max_step=0.01)
    standalone = fb.simulate(_incline(0.2))
    # friction slows the slide down the incline (0.2 < tan 0.3): the rough body ends 0.09 behind the smooth one
    assert np.linalg.norm(smooth.head[-1] - rough.head[-1]) > 0.05
    assert np.abs(rough.head - standalone.head).max() < 1e-8        # the same law as the model layer's


def test_the_readme_contact_script_assembles_without_the_warning(capfd):
    import exudyn as exu

    from exu_floatbeam.exudyn_model import add_float_beam, add_gravity, add_substrate_contact
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    beam = fb.paper_beam()
    robot = add_float_beam(mbs, beam, fb.modal_basis(beam, 2), position=(1.0, 0.3))
    add_gravity(mbs, robot, 1.0)
    add_substrate_contact(mbs, robot, fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0)), friction=0.3)
    mbs.Assemble()
    out = capfd.readouterr()
    assert WARNING not in out.out + out.err
