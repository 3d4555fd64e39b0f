"""The body loads beyond the feedback in the compiled right-hand side: gravity, modal damping, plane friction,
muscle couples, rotation damping and the substrate contact on the exact closed-form curves.

The same laws as :mod:`exu_floatbeam.model.loads.body_forces`, :mod:`exu_floatbeam.model.loads.muscle` and
:mod:`exu_floatbeam.model.loads.contact` (the tested references), added to the generalized
force of :func:`exu_floatbeam.kernels.rhs.rhs` for the dynamic deformation. They enter the kernels as one named
tuple, :class:`LoadArrays`, a slot of :class:`~exu_floatbeam.kernels.packing.PackedModel`; a load the scenario
does not ask for is off (its flag False, its arrays placeholders of shape (1,) or (1, 1)).

Adding a compiled load (the pattern every load here follows):

1. its arrays and scalars as fields of :class:`LoadArrays` (a flag ``<name>_on`` first);
2. an inlined kernel ``_<name>(...)`` below that adds its generalized force to ``force`` (shape (3 + m,)),
   taking single arrays and scalars (a tuple of arrays handed to an inlined helper is copied, and numba then
   counts references to all its arrays at every call), and its call in :func:`add_body_loads`;
3. the packing of the :class:`~exu_floatbeam.model.loads.base.BodyLoad` into those fields in
   :func:`load_arrays` (keyed by the load's type in :data:`COMPILED_LOADS`);
4. the Scenario field's ``"on"`` in :data:`exu_floatbeam.kernels.COMPILED_VARIANTS`, and the load in
   tests/unit/test_compiled_variants.py, which checks every declared variant against the numpy path.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..model.loads.body_forces import Gravity, ModalDamping, PlaneFriction
from ..model.loads.contact import SubstrateContact
from ..model.loads.muscle import MuscleCouple, RotationDamping
from ..model.stations import station_psi
from .curves import curve_spec
from .plane_friction import add_plane_friction
from .substrate_contact import FACETS, add_contact, add_facet_contact

FAST = {"reassoc", "contract", "nsz", "arcp"}
INLINE = dict(cache=True, error_model="numpy", inline="always", fastmath=FAST)


class LoadArrays(NamedTuple):
    """The compiled body loads of one model (placeholders where a load is off).

    Attributes
    ----------
    gravity_on : bool
    gravity : ndarray, shape (2,)
        ``g e_g``.
    damping_on : bool
    damping : ndarray, shape (m, m)
        The modal damping matrix D (:func:`~exu_floatbeam.model.loads.body_forces.modal_damping_matrix`).
    friction_on : bool
    friction : ndarray, shape (6,)
        The plane friction's forward, backward and lateral coefficients, g, the regularization velocity and the
        slip tolerance.
    friction_psi : ndarray, shape (N, m)
        ``psi(x_j)`` of the stations as rows on q (the sections' angles).
    muscle_on : bool
    muscle : ndarray, shape (3,)
        The muscle couples' angular frequency omega, phase and ramp time.
    muscle_sin, muscle_cos : ndarray, shape (3 + m,)
        Their generalized forces F_s, F_c (:class:`~exu_floatbeam.model.loads.muscle.MuscleCouple`).
    rotation_on : bool
    rotation : ndarray, shape (1 + m, 1 + m)
        The rotation damping matrix D on (theta, q) (:class:`~exu_floatbeam.model.loads.muscle.RotationDamping`).
    contact_on : bool
    contact_kind : int
        The contact substrate's :class:`~exu_floatbeam.kernels.curves.CurveSpec` kind, or
        :data:`~exu_floatbeam.kernels.substrate_contact.FACETS` for the facet geometry.
    contact_curve : ndarray, shape (8,)
        The contact substrate's :class:`~exu_floatbeam.kernels.curves.CurveSpec` parameters (exact geometry).
    contact_vertices : ndarray, shape (K + 1, 2)
        The facets' vertices (facet geometry; placeholder of shape (2, 2) otherwise).
    contact : ndarray, shape (7,)
        R, the side's sign (+1 left, -1 right), k, c, mu, the regularization velocity
        (:class:`~exu_floatbeam.model.loads.contact.Contact`) and the facets searched on either side of the
        nearest.
    """

    gravity_on: bool
    gravity: np.ndarray
    damping_on: bool
    damping: np.ndarray
    friction_on: bool
    friction: np.ndarray
    friction_psi: np.ndarray
    muscle_on: bool
    muscle: np.ndarray
    muscle_sin: np.ndarray
    muscle_cos: np.ndarray
    rotation_on: bool
    rotation: np.ndarray
    contact_on: bool
    contact_kind: int
    contact_curve: np.ndarray
    contact_vertices: np.ndarray
    contact: np.ndarray


COMPILED_LOADS = (Gravity, ModalDamping, PlaneFriction, MuscleCouple, RotationDamping, SubstrateContact)
"""The :class:`~exu_floatbeam.model.loads.base.BodyLoad` types the kernels evaluate (exact types: a user's
subclass keeps its own ``generalized_force`` on the numpy path; :func:`uncovered_part` names what of such a load
they do not cover)."""


def uncovered_part(load) -> str | None:
    """What of a load of :data:`COMPILED_LOADS` the kernels do not cover (``None``: all of it).

    Parameters
    ----------
    load : BodyLoad

    Returns
    -------
    str or None
        The substrate contact on the exact geometry of a substrate without a closed form
        (``"the contact substrate SplineCurve"``).
    """
    if type(load) is SubstrateContact and load.facets is None:
        if curve_spec(load.substrate) is None:
            return f"the contact substrate {type(load.substrate).__name__}"
    return None


def _contact_fields(contact) -> dict:
    """The substrate contact's fields of :class:`LoadArrays` (placeholders when off)."""
    if contact is None:
        return dict(contact_on=False, contact_kind=0, contact_curve=np.zeros(8), contact_vertices=np.zeros((2, 2)),
                    contact=np.zeros(7))
    law, facets = contact.contact, contact.facets
    values = [contact.radius, contact.side_sign, law.stiffness, law.damping_per_length(), law.friction,
              law.regularization_velocity, 0.0]
    if facets is not None:
        values[6] = math.ceil(contact.radius / facets.segment_length) + 2     # as facet_contacts' window
        return dict(contact_on=True, contact_kind=FACETS, contact_curve=np.zeros(8),
                    contact_vertices=np.ascontiguousarray(facets.vertices, dtype=float), contact=np.array(values))
    spec = curve_spec(contact.substrate)
    return dict(contact_on=True, contact_kind=int(spec.kind), contact_curve=np.ascontiguousarray(spec.parameters),
                contact_vertices=np.zeros((2, 2)), contact=np.array(values))


def load_arrays(loads, body) -> LoadArrays:
    """Pack the body loads of :data:`COMPILED_LOADS` (each at most once).

    Parameters
    ----------
    loads : tuple of BodyLoad
        Of the types in :data:`COMPILED_LOADS` only.
    body : FloatingBody

    Returns
    -------
    LoadArrays
    """
    by_type = {type(load): load for load in loads}
    gravity, damping, friction, muscle, rotation, contact = (by_type.get(cls) for cls in COMPILED_LOADS)
    none2, none1 = np.zeros((1, 1)), np.zeros(1)
    law = None if friction is None else friction.law
    wave = None if muscle is None else muscle.law
    return LoadArrays(
        gravity_on=gravity is not None,
        gravity=np.zeros(2) if gravity is None else np.ascontiguousarray(gravity.vector, dtype=float),
        damping_on=damping is not None,
        damping=none2 if damping is None else np.ascontiguousarray(damping.matrix, dtype=float),
        friction_on=friction is not None,
        friction=none1 if law is None else np.array([law.forward, law.backward, law.lateral, law.gravity,
                                                     law.regularization_velocity, law.slip_tolerance]),
        friction_psi=none2 if friction is None else np.ascontiguousarray(station_psi(body), dtype=float),
        muscle_on=muscle is not None,
        muscle=none1 if wave is None else np.array([wave.angular_frequency, wave.phase, wave.ramp_time]),
        muscle_sin=none1 if muscle is None else np.ascontiguousarray(muscle.sin_force, dtype=float),
        muscle_cos=none1 if muscle is None else np.ascontiguousarray(muscle.cos_force, dtype=float),
        rotation_on=rotation is not None,
        rotation=none2 if rotation is None else np.ascontiguousarray(rotation.matrix, dtype=float),
        **_contact_fields(contact))


@njit(**INLINE)
def _gravity(zeta, g, mass, first_moment, shape_sum, force):
    """Adds the gravity of :class:`~exu_floatbeam.model.loads.body_forces.Gravity` to ``force``."""
    m = zeta.shape[0] - 3
    cx, cy = first_moment[0], first_moment[1]
    for j in range(m):
        cx += shape_sum[0, j] * zeta[3 + j]
        cy += shape_sum[1, j] * zeta[3 + j]
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    gx, gy = g[0], g[1]
    force[0] += mass * gx
    force[1] += mass * gy
    force[2] += (-sin * cx - cos * cy) * gx + (cos * cx - sin * cy) * gy        # (A J c) . g
    lx, ly = cos * gx + sin * gy, -sin * gx + cos * gy                         # A^T g
    for j in range(m):
        force[3 + j] += shape_sum[0, j] * lx + shape_sum[1, j] * ly


@njit(**INLINE)
def _modal_damping(zeta_dot, damping, force):
    """Adds ``-D q_dot`` of :class:`~exu_floatbeam.model.loads.body_forces.ModalDamping` to ``force``."""
    m = zeta_dot.shape[0] - 3
    for i in range(m):
        acc = 0.0
        for j in range(m):
            acc += damping[i, j] * zeta_dot[3 + j]
        force[3 + i] -= acc


@njit(**INLINE)
def _muscle_couples(t, wave, sin_force, cos_force, force):
    """Adds ``r(t) (sin(omega t + phase) F_s + cos(omega t + phase) F_c)`` of
    :class:`~exu_floatbeam.model.loads.muscle.MuscleCouple` to ``force``."""
    ramp = min(1.0, max(0.0, t / wave[2]))
    arg = wave[0] * t + wave[1]
    a, b = ramp * math.sin(arg), ramp * math.cos(arg)
    for i in range(force.shape[0]):
        force[i] += a * sin_force[i] + b * cos_force[i]


@njit(**INLINE)
def _rotation_damping(zeta_dot, rotation, force):
    """Adds ``-D (theta_dot, q_dot)`` of :class:`~exu_floatbeam.model.loads.muscle.RotationDamping` to ``force``."""
    n = rotation.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += rotation[i, j] * zeta_dot[2 + j]
        force[2 + i] -= acc


@njit(**INLINE)
def add_body_loads(t, zeta, zeta_dot, gravity_on, gravity, damping_on, damping, friction_on, friction, friction_psi,
                   muscle_on, muscle, muscle_sin, muscle_cos, rotation_on, rotation, contact_on, contact_kind,
                   contact_curve, contact_vertices, contact, mass, first_moment, shape_sum, axis_shapes, stations,
                   weights, force):
    """Adds the generalized forces of the loads that are on to ``force`` (shape (3 + m,)).

    Parameters
    ----------
    t : float
    zeta, zeta_dot : ndarray, shape (3 + m,)
    gravity_on, gravity, damping_on, damping, friction_on, friction, friction_psi, muscle_on, muscle, muscle_sin,
    muscle_cos, rotation_on, rotation, contact_on, contact_kind, contact_curve, contact_vertices, contact
        The fields of :class:`LoadArrays`.
    mass : float
    first_moment : ndarray, shape (2,)
    shape_sum : ndarray, shape (2, m)
    axis_shapes : ndarray, shape (N, 2, m)
    stations, weights : ndarray, shape (N,)
        The body's arrays (:class:`~exu_floatbeam.kernels.packing.BodyArrays`).
    force : ndarray, shape (3 + m,)
        Added to.
    """
    if gravity_on:
        _gravity(zeta, gravity, mass, first_moment, shape_sum, force)
    if damping_on:
        _modal_damping(zeta_dot, damping, force)
    if friction_on:
        add_plane_friction(zeta, zeta_dot, stations, axis_shapes, friction_psi, weights, friction[0], friction[1],
                           friction[2], friction[3], friction[4], friction[5], force)
    if muscle_on:
        _muscle_couples(t, muscle, muscle_sin, muscle_cos, force)
    if rotation_on:
        _rotation_damping(zeta_dot, rotation, force)
    if contact_on and contact_kind == FACETS:
        add_facet_contact(zeta, zeta_dot, stations, axis_shapes, weights, contact_vertices, int(contact[6]),
                          contact[0], contact[1], contact[2], contact[3], contact[4], contact[5], force)
    elif contact_on:
        add_contact(zeta, zeta_dot, stations, axis_shapes, weights, contact_kind, contact_curve, contact[0],
                    contact[1], contact[2], contact[3], contact[4], contact[5], force)
