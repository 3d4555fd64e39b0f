"""Which of a Scenario's variants the Exudyn engine supports: :data:`SUPPORTED_VARIANTS`, declared once.

For every Scenario field that chooses a variant (a name of a registered
family, e.g. ``head_feedback``) or switches a part of the model on
(``gravity > 0``, ``contact`` given, ...: ``"off"``/``"on"``), the names of
the choices this engine builds. The engine's lookups ask :func:`check_supported`
(build_system for a whole Scenario, add_path_following and add_float_beam for
their variants) and refuse the others with an error that names the field and
what is supported; ``tests/unit/test_exudyn_variants.py`` builds every declared
choice and checks that every other registered one is refused.
"""

from __future__ import annotations

from ..errors import ParameterError

ON_OFF = ("off", "on")

# Scenario field -> the choices the Exudyn engine supports (names of the field's family, or "off"/"on")
SUPPORTED_VARIANTS: dict[str, tuple[str, ...]] = {
    "deformation": ("dynamic",),          # the FFRF object carries the modal inertia: no quasi-static form
    "head_feedback": ("frame", "section"),
    "shape_feedback": ("modal", "nodal"),
    "basis": ("free_free", "attachment", "krylov", "curvature"),
    "elastic": ("linear", "exact_strain"),
    "orientation_target": ("head_tangent", "mean_axis"),
    "curvature_feedforward": ON_OFF,
    "spring_reaction": ON_OFF,
    "gravity": ON_OFF,
    "contact": ON_OFF,
    "plane_friction": ON_OFF,
    "modal_damping": ON_OFF,
    "path_following": ON_OFF,
}

_WHY_NOT = {"deformation": "the FFRF object carries the modal inertia; use engine='galerkin' for 'quasi_static'"}


def check_supported(field: str, choice) -> str:
    """The name of ``choice`` if the Exudyn engine supports it for ``field``, else a ParameterError.

    Parameters
    ----------
    field : str
        A key of :data:`SUPPORTED_VARIANTS`.
    choice : str or Variant
        The variant (its name) or ``"off"``/``"on"``.

    Returns
    -------
    str
    """
    name = str(choice)
    supported = SUPPORTED_VARIANTS[field]
    if name not in supported:
        why = f" ({_WHY_NOT[field]})" if field in _WHY_NOT else ""
        what = f"={supported[0]!r} only" if len(supported) == 1 else f" in {supported}"
        raise ParameterError(f"engine 'exudyn' supports {field}{what}, got {name!r}{why}")
    return name


def scenario_choices(scenario) -> dict[str, str]:
    """The choice a Scenario makes for every field of :data:`SUPPORTED_VARIANTS`.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    dict of str to str
    """
    on = {"curvature_feedforward": scenario.curvature_feedforward > 0.0, "spring_reaction": scenario.spring_reaction,
          "gravity": scenario.gravity > 0.0, "contact": scenario.contact is not None,
          "plane_friction": scenario.plane_friction is not None, "modal_damping": scenario.modal_damping > 0.0,
          "path_following": scenario.path_following}
    choices = {field: ON_OFF[int(bool(value))] for field, value in on.items()}
    for field in ("deformation", "head_feedback", "shape_feedback", "basis", "elastic", "orientation_target"):
        choices[field] = getattr(scenario, field).name
    return choices


def check_scenario(scenario) -> None:
    """Raise a ParameterError naming the first field whose choice the Exudyn engine does not support.

    A user's own basis object (``basis="custom"``) is supported: the engine takes any
    :class:`~exu_floatbeam.model.basis.Basis`.

    Parameters
    ----------
    scenario : Scenario
    """
    for field, name in scenario_choices(scenario).items():
        if not (field == "basis" and name == "custom"):
            check_supported(field, name)
