"""The Exudyn engine's declaration of the variants it supports (exudyn_model.SUPPORTED_VARIANTS) is the truth.

Every variant the package registers in a family is either declared, and then the engine builds a scenario with
it, or not declared, and then the engine refuses it with an error that names the field and what is supported.
The on/off parts of the model (gravity, contact, ...) likewise. The families the engine takes through their
protocol (BY_PROTOCOL) are declared whole; a user's own member of one runs (tests/cross_validation/test_seams.py).
"""
import pytest

pytest.importorskip("exudyn")

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.exudyn_model import SUPPORTED_VARIANTS, build_system  # noqa: E402
from exu_floatbeam.exudyn_model.feedback import HEAD_ADAPTERS, SHAPE_ADAPTERS  # noqa: E402
from exu_floatbeam.exudyn_model.supported import BY_PROTOCOL  # noqa: E402
from exu_floatbeam.model.basis import BasisFamily  # noqa: E402
from exu_floatbeam.model.deformation import Deformation  # noqa: E402
from exu_floatbeam.model.elastic import ElasticLaw  # noqa: E402
from exu_floatbeam.model.head import HeadFeedback  # noqa: E402
from exu_floatbeam.model.shape import ShapeFeedback  # noqa: E402
from exu_floatbeam.model.target import OrientationTarget  # noqa: E402
from exu_floatbeam.variant_choices import USER_DEFINED  # noqa: E402

FAMILIES = {"deformation": Deformation, "head_feedback": HeadFeedback, "shape_feedback": ShapeFeedback,
            "basis": BasisFamily, "elastic": ElasticLaw, "orientation_target": OrientationTarget}
LINE = fb.StraightLine(start=(0.0, 0.0), end=(40.0, 0.0))
# a scenario that turns each on/off part on (contact: the body resting on a line, its radius above it)
SWITCHED_ON = {"curvature_feedforward": dict(curvature_feedforward=1.0), "spring_reaction": dict(spring_reaction=True),
               "gravity": dict(gravity=0.1), "contact": dict(contact=fb.Contact(radius=0.1), substrate=LINE,
                                                             initial_head_offset=(0.0, 0.2)),
               "plane_friction": dict(plane_friction=fb.PlaneFrictionLaw()), "modal_damping": dict(modal_damping=0.01),
               "muscle_torques": dict(muscle_torques=fb.MuscleTorques(period=2.0)),
               "rotation_damping": dict(rotation_damping=1.0), "path_following": dict(path_following=True),
               "head_ramp": dict(head_ramp=1.0)}
SWITCHED_OFF = {"path_following": dict(path_following=False)}


def _package_names(family) -> tuple[str, ...]:
    """The names the package registers in ``family`` (a user's, e.g. another test's, registers there too)."""
    return tuple(n for n in family.names() if family._registry[n].__module__.startswith("exu_floatbeam."))


CASES = [(field, name) for field, family in FAMILIES.items() for name in _package_names(family)] + \
        [(field, state) for field in SWITCHED_ON for state in ("off", "on")]


def _scenario(field: str, choice: str) -> fb.Scenario:
    base = dict(deformation="dynamic", n_modes=1, t_end=1.0)
    if field in FAMILIES:
        changes = {field: choice}
    else:
        changes = SWITCHED_ON[field] if choice == "on" else SWITCHED_OFF.get(field, {})
    return fb.paper_scenario(**{**base, **changes})


def test_the_declaration_names_every_field_and_only_registered_choices():
    assert set(SUPPORTED_VARIANTS) == set(FAMILIES) | set(SWITCHED_ON)
    for field, names in SUPPORTED_VARIANTS.items():
        known = _package_names(FAMILIES[field]) if field in FAMILIES else ("off", "on")
        if field == "basis":
            known += ("custom",)        # a Basis object given directly (model.basis.GivenBasis, named "custom")
        declared = set(names) - {USER_DEFINED}
        assert declared and declared <= set(known), (field, names)
        if field in BY_PROTOCOL:
            assert declared == set(known) and USER_DEFINED in names, \
                f"{field}: a family taken by its protocol is declared whole, a user's member too"
    # the adapters are those of the declared variants
    assert set(HEAD_ADAPTERS) == set(SUPPORTED_VARIANTS["head_feedback"])
    assert set(SHAPE_ADAPTERS) == set(SUPPORTED_VARIANTS["shape_feedback"])


@pytest.mark.parametrize("field, choice", CASES, ids=[f"{f}={c}" for f, c in CASES])
def test_every_registered_variant_is_built_if_declared_and_refused_if_not(field, choice):
    scenario = _scenario(field, choice)
    assert scenario.variant_choices()[field] == choice
    if choice in SUPPORTED_VARIANTS[field]:
        system = build_system(scenario)
        assert system.items.belongs_to(system.mbs)
        zeta, _ = system.items.coordinates(system.mbs)       # at the scenario's start
        head, angle = scenario.initial_placement()
        assert zeta.shape == (system.items.body.n_coordinates,)
        assert abs(zeta[0] - head[0]) + abs(zeta[1] - head[1]) + abs(zeta[2] - angle) < 1e-12
        assert (system.following is None) == (not scenario.path_following)
    else:
        with pytest.raises(fb.ParameterError, match=rf"engine 'exudyn' supports {field}.*, got '{choice}'"):
            build_system(scenario)
