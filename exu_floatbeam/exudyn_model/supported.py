"""Which of a Scenario's variants the Exudyn engine supports: :data:`SUPPORTED_VARIANTS`, declared once.

For every Scenario field that chooses a variant (a name of a registered
family, e.g. ``head_feedback``) or switches a part of the model on
(``gravity > 0``, ``contact`` given, ...: ``"off"``/``"on"``), the names of
the choices this engine builds. The engine's lookups ask :func:`check_supported`
(build_system for a whole Scenario, add_path_following and add_float_beam for
their variants) and refuse the others with an error that names the field and
what is supported; ``tests/unit/test_exudyn_variants.py`` builds every declared
choice and checks that every other registered one of the package is refused.

The families of :data:`BY_PROTOCOL` need no adapter: the engine takes any of
their members through the family's protocol (a :class:`~exu_floatbeam.model.basis.Basis`,
an elastic force, a target's ``bind``), a user's own as well; their entries name the package's.
"""

from __future__ import annotations

from ..errors import ParameterError
from ..variant_choices import OFF_ON as ON_OFF
from ..variant_choices import USER_DEFINED, choice_name

# Scenario field -> the choices the Exudyn engine supports (names of the field's family, or "off"/"on")
SUPPORTED_VARIANTS: dict[str, tuple[str, ...]] = {
    "deformation": ("dynamic",),          # the FFRF object carries the modal inertia: no quasi-static form
    "head_feedback": ("frame", "section"),
    "shape_feedback": ("modal", "nodal"),
    "basis": ("free_free", "attachment", "krylov", "curvature", "custom", USER_DEFINED),
    "elastic": ("linear", "exact_strain", USER_DEFINED),
    "orientation_target": ("head_tangent", "mean_axis", USER_DEFINED),
    "curvature_feedforward": ON_OFF,
    "spring_reaction": ON_OFF,
    "gravity": ON_OFF,
    "contact": ON_OFF,
    "plane_friction": ON_OFF,
    "modal_damping": ON_OFF,
    "muscle_torques": ON_OFF,        # generic forceUserFunction contributions (BodyLoadForce)
    "rotation_damping": ON_OFF,
    "path_following": ON_OFF,
    "head_ramp": ("off",),
}

# how the engine implements a part beyond the choice of the Scenario field (ExudynOptions names the option):
# contact "on" is held with the package's loads (the compiled law of Contact.geometry, one Python call per step;
# the implicit solver) or Exudyn's GeneralContact on facets (the explicit solvers, or asked: contact="general_contact")
IMPLEMENTATIONS: dict[str, tuple[str, ...]] = {"contact": ("held", "general_contact")}

# the fields whose every variant the engine takes through the family's protocol (no adapter per variant)
BY_PROTOCOL = frozenset({"basis", "elastic", "orientation_target"})

_WHY_NOT = {"deformation": "the FFRF object carries the modal inertia; use engine='galerkin' for 'quasi_static'",
            "head_ramp": "its head loads are not ramped; use engine='galerkin' for a ramped start"}


def check_supported(field: str, choice) -> str:
    """The name of ``choice`` if the Exudyn engine supports it for ``field``, else a ParameterError.

    Parameters
    ----------
    field : str
        A key of :data:`SUPPORTED_VARIANTS`.
    choice : str or Variant
        The variant (its declared name, :func:`~exu_floatbeam.variant_choices.choice_name`) or ``"off"``/``"on"``.

    Returns
    -------
    str
    """
    name = choice if isinstance(choice, str) else choice_name(choice)
    supported = SUPPORTED_VARIANTS[field]
    if name not in supported:
        why = f" ({_WHY_NOT[field]})" if field in _WHY_NOT else ""
        what = f"={supported[0]!r} only" if len(supported) == 1 else f" in {supported}"
        raise ParameterError(f"engine 'exudyn' supports {field}{what}, got {name!r}{why}")
    return name


def check_scenario(scenario) -> None:
    """Raise a ParameterError naming the first field whose choice the Exudyn engine does not support.

    Parameters
    ----------
    scenario : Scenario
    """
    for field, name in scenario.variant_choices().items():
        check_supported(field, name)
