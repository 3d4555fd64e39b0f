"""The model choices a Scenario makes, by field, as the engines' declarations of what they support read them.

An engine declares what it runs as a dict from the field names of :data:`VARIANT_FIELDS` to the choice names
it supports (:data:`exu_floatbeam.galerkin.SUPPORTED_VARIANTS`, :data:`exu_floatbeam.kernels.COMPILED_VARIANTS`).
A variant field's choice is the name of the package's variant (``"section"``), or :data:`USER_DEFINED` for a
variant class defined outside the package (a user's :class:`~exu_floatbeam.model.elastic.ElasticLaw`, say),
which an engine supports when it runs the family through its interface; an on/off field's choice is ``"off"``
or ``"on"``.
"""

from __future__ import annotations

USER_DEFINED = "user-defined"
OFF_ON = ("off", "on")
# the fields holding a variant object (a family of named choices)
VARIANT_OBJECT_FIELDS = ("deformation", "head_feedback", "shape_feedback", "basis", "elastic", "orientation_target")
# the fields that switch a part of the model on or off (a gain or a law, 0 or None when off)
ON_OFF_FIELDS = ("curvature_feedforward", "spring_reaction", "gravity", "contact", "plane_friction",
                 "modal_damping", "muscle_torques", "rotation_damping", "path_following",
                 "head_ramp")
VARIANT_FIELDS = VARIANT_OBJECT_FIELDS + ON_OFF_FIELDS


def _is_on(scenario, field: str) -> bool:
    value = getattr(scenario, field)
    if field in ("contact", "plane_friction", "muscle_torques"):
        return value is not None
    if field in ("spring_reaction", "path_following"):
        return bool(value)
    return value != 0.0            # curvature_feedforward, gravity, the dampings: a gain; head_ramp: 0 is off


def choice_name(variant) -> str:
    """The name a declaration lists ``variant`` under: its registered name, or :data:`USER_DEFINED`.

    Parameters
    ----------
    variant : Variant
        A variant object of one of the package's families (or of a user's subclass).

    Returns
    -------
    str
    """
    own = type(variant).__module__.partition(".")[0] == __name__.partition(".")[0]
    return variant.name if own else USER_DEFINED


def variant_choices(scenario) -> dict[str, str]:
    """The choice ``scenario`` makes in every field of :data:`VARIANT_FIELDS`.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    dict of str to str
        Field name to choice name: a variant's name or :data:`USER_DEFINED`; ``"off"`` or ``"on"``.
    """
    choices = {}
    for field in VARIANT_OBJECT_FIELDS:
        choices[field] = choice_name(getattr(scenario, field))
    for field in ON_OFF_FIELDS:
        choices[field] = OFF_ON[_is_on(scenario, field)]
    return choices


def first_unsupported(scenario, declaration: dict[str, tuple[str, ...]]) -> str | None:
    """The first choice of ``scenario`` that ``declaration`` does not list, as a phrase; None if it lists all.

    Parameters
    ----------
    scenario : Scenario
    declaration : dict of str to tuple of str
        Field name to the supported choice names (every field of :data:`VARIANT_FIELDS`).

    Returns
    -------
    str or None
        E.g. ``"orientation_target='mean_axis'"``, or ``"the user-defined elastic law _Softer"``.
    """
    for field, choice in variant_choices(scenario).items():
        if choice in declaration[field]:
            continue
        if choice == USER_DEFINED:
            return f"the user-defined {field} {type(getattr(scenario, field)).__name__}"
        return f"{field}={choice!r}"
    return None
