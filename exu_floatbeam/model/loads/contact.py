"""Unilateral contact with the substrate: penalty normal force and regularized Coulomb friction at the stations.

One law for both engines, the one Exudyn's ``GeneralContact`` applies between a
sphere on each station marker and the substrate's triangles (docs/contact.md).
Station j (axis point chi_j, velocity v_j, quadrature weight w_j = its mass) has
a contact sphere of radius R. With the closest substrate point f_j, the unit
normal n_j = (chi_j - f_j) / |chi_j - f_j| toward the body and the gap
g_j = (chi_j - f_j) . n_side - R (n_side the normal of the body's ``side``), the
station is in contact while 0 < g_j + R and g_j < 0, and then

    p_j   = -(k w_j g_j + c w_j g_j_dot),     g_j_dot = n_j . v_j,     c = 2 zeta sqrt(k)
    F_j   = p_j n_j - mu p_j v_t / max(|v_t|, v_reg),   v_t = v_j - (n_j . v_j) n_j

(k: stiffness per unit length, a Winkler foundation; zeta: the damping ratio
of a station's mass w_j on its spring k w_j; mu: friction coefficient; v_reg:
the regularization velocity below which friction grows linearly). As in
Exudyn, p_j is not clipped at zero while the spheres overlap (a fast release
pulls), and friction acts at the axis point: the moment R F_t about it is left out.

The substrate's geometry is the exact curve (closest point, the standalone
solver's default) or its facets (:class:`Facets`, a polyline with vertices on
the curve, the triangles of the Exudyn engine). On a convex substrate a
facet of length ds lies at most its sagitta ds^2 / (8 rho) inside the curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..._validate import FieldsDict, choice, nonnegative, positive
from ...errors import ParameterError
from ...substrate import Curve
from ..body import FloatingBody
from ..stations import station_generalized_force, station_motion
from .base import BodyLoad
from .facets import Facets, exact_projection, facet_contacts

SIDES = ("left", "right")
GEOMETRIES = ("exact", "facets")
START_INSIDE_FRACTION = 0.5   # a start with a station deeper than this fraction of R is refused


@dataclass(frozen=True, kw_only=True)
class Contact(FieldsDict):
    """Contact of the body with its substrate (a Scenario's ``contact``; module docstring for the law).

    Parameters
    ----------
    stiffness : float
        k, normal force per unit length per unit penetration (nondimensional, a
        Winkler modulus); the static penetration under the weight is g / k.
    damping_ratio : float
        zeta of each station's normal vibration (0: elastic contact, restitution 1).
    friction : float
        Coulomb coefficient mu (>= 0).
    regularization_velocity : float
        v_reg: below this sliding speed friction grows linearly (sticking bodies creep at about
        v_reg tan(a) / mu on an incline a).
    radius : float or None
        R, the contact radius around the axis; default the half-thickness of a rectangular section,
        sqrt(3 alpha2).
    side : {"left", "right"}
        The side of the substrate (seen along increasing s) the body is on; left is above a curve
        run in +x.
    segment_length : float or None
        Facet length of the Exudyn engine's substrate (and of ``geometry="facets"``); default the length
        whose sagitta on the most curved part is 1e-5 (straight parts: one facet per unit length).
    geometry : {"exact", "facets"}
        The standalone solver's substrate: the exact curve (default) or the facets.
    """

    stiffness: float = 1e4
    damping_ratio: float = 0.5
    friction: float = 0.0
    regularization_velocity: float = 1e-3
    radius: float | None = None
    side: str = "left"
    segment_length: float | None = None
    geometry: str = "exact"

    def __post_init__(self):
        object.__setattr__(self, "stiffness", positive("stiffness", self.stiffness))
        object.__setattr__(self, "damping_ratio", nonnegative("damping_ratio", self.damping_ratio))
        object.__setattr__(self, "friction", nonnegative("friction", self.friction))
        object.__setattr__(self, "regularization_velocity",
                           positive("regularization_velocity", self.regularization_velocity))
        if self.radius is not None:
            object.__setattr__(self, "radius", positive("radius", self.radius))
        if self.segment_length is not None:
            object.__setattr__(self, "segment_length", positive("segment_length", self.segment_length))
        choice("side", self.side, SIDES)
        choice("geometry", self.geometry, GEOMETRIES)

    def contact_radius(self, body: FloatingBody) -> float:
        """R for ``body`` (the given radius, or the half-thickness sqrt(3 alpha2)).

        Parameters
        ----------
        body : FloatingBody

        Returns
        -------
        float
        """
        return self.radius if self.radius is not None else math.sqrt(3.0 * body.beam.alpha2)

    def damping_per_length(self) -> float:
        """c = 2 zeta sqrt(k): damping per unit length (unit mass per length).

        Returns
        -------
        float
        """
        return 2.0 * self.damping_ratio * math.sqrt(self.stiffness)

    def stable_step(self, gravity: float = 1.0) -> float:
        """The largest step an explicit Runge-Kutta method (stability radius ~2.8) takes stably in contact.

        The normal vibration of a station has omega = sqrt(k) and the damping 2 zeta sqrt(k); the sticking
        friction is a damper mu g / v_reg per unit mass.

        Parameters
        ----------
        gravity : float
            The load pressing the body on (per unit mass), for the friction bound.

        Returns
        -------
        float
        """
        omega = math.sqrt(self.stiffness)
        normal = 2.8 / (omega * (self.damping_ratio + math.sqrt(1.0 + self.damping_ratio ** 2)))
        rate = self.friction * max(gravity, 0.0) / self.regularization_velocity
        return min(normal, 2.8 / rate) if rate > 0.0 else normal


@dataclass(frozen=True)
class ContactState:
    """The contact law at one state, per station (:meth:`SubstrateContact.state`).

    Attributes
    ----------
    gap : ndarray, shape (N,)
        g_j: distance to the substrate minus R where in contact (negative: penetration), +inf elsewhere.
    active : ndarray of bool, shape (N,)
    normal : ndarray, shape (N, 2)
        n_j, toward the body.
    normal_force : ndarray, shape (N,)
        p_j (zero where not in contact).
    friction_force : ndarray, shape (N, 2)
    force : ndarray, shape (N, 2)
        p_j n_j + friction, global.
    energy : float
        Stored in the contact springs, sum 1/2 k w_j g_j^2.
    dissipation : float
        Power lost to contact damping and friction (>= 0 while p_j >= 0).
    """

    gap: np.ndarray
    active: np.ndarray
    normal: np.ndarray
    normal_force: np.ndarray
    friction_force: np.ndarray
    force: np.ndarray
    energy: float
    dissipation: float

    @property
    def total_force(self) -> np.ndarray:
        """Sum of the station forces, shape (2,)."""
        return self.force.sum(axis=0)


class SubstrateContact(BodyLoad):
    """The contact law (module docstring) as a body load.

    Parameters
    ----------
    body : FloatingBody
    substrate : Curve
    contact : Contact
    geometry : {"exact", "facets"}, optional
        Overrides ``contact.geometry``.
    """

    name = "substrate contact"

    def __init__(self, body: FloatingBody, substrate: Curve, contact: Contact, geometry: str | None = None):
        self.body, self.substrate, self.contact = body, substrate, contact
        self.geometry = geometry or contact.geometry
        self.radius = contact.contact_radius(body)
        self.side_sign = 1.0 if contact.side == "left" else -1.0
        self.stiffness = contact.stiffness * body.weights          # k w_j
        self.damping = contact.damping_per_length() * body.weights  # c w_j
        self.facets = Facets.from_curve(substrate, contact.segment_length) if self.geometry == "facets" else None

    def _project(self, points):
        if self.facets is not None:
            return self.facets.project(points, self.side_sign)
        return exact_projection(self.substrate, points, self.side_sign)

    def state(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> ContactState:
        """The law at a state, per station.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ContactState
        """
        return self._evaluate(zeta, zeta_dot)[0]

    def _contacts(self, points):
        """(station, distance, normal, factor) of every contact (one per station at most on the exact curve)."""
        if self.facets is not None:
            return facet_contacts(self.facets, points, self.side_sign, self.radius)
        signed, normal = exact_projection(self.substrate, points, self.side_sign)
        rows = np.flatnonzero((signed > 0.0) & (signed < self.radius))
        return rows, signed[rows], normal[rows], np.ones(len(rows))

    def _law(self, points, velocities):
        """The law at stations stacked from any number of states, (P, 2) each (station j of a state at row
        ``P_state N + j``): per station its normal force, normal and friction parts of the force, gap; per
        contact its station row, energy density and dissipation."""
        n, total = len(self.body.stations), len(points)
        rows, distance, normal, factor = self._contacts(points)
        station = rows % n
        gap_c = distance - self.radius
        v = velocities[rows]
        vn = np.sum(normal * v, axis=1)
        p = -factor * (self.stiffness[station] * gap_c + self.damping[station] * vn)
        tangential = v - vn[:, None] * normal
        speed = np.linalg.norm(tangential, axis=1)
        friction_c = (-self.contact.friction * p / np.maximum(speed, self.contact.regularization_velocity))[:, None] \
            * tangential
        normal_force = np.bincount(rows, p, minlength=total)
        normal_part = np.zeros((total, 2))
        friction = np.zeros((total, 2))
        np.add.at(normal_part, rows, p[:, None] * normal)
        np.add.at(friction, rows, friction_c)
        gap = np.full(total, np.inf)
        np.minimum.at(gap, rows, gap_c)
        energy = 0.5 * factor * self.stiffness[station] * gap_c ** 2
        loss = factor * self.damping[station] * vn ** 2 - np.sum(friction_c * tangential, axis=1)
        return rows, normal_force, normal_part, friction, gap, energy, loss

    def _evaluate(self, zeta, zeta_dot):
        points, velocities, local = station_motion(self.body, zeta, zeta_dot)
        n = len(points)
        rows, normal_force, normal_part, friction, gap, energy, loss = self._law(points, velocities)
        direction = np.zeros((n, 2))
        lengths = np.linalg.norm(normal_part, axis=1)
        hit = lengths > 0.0
        direction[hit] = normal_part[hit] / lengths[hit, None]
        state = ContactState(gap=gap, active=np.bincount(rows, minlength=n) > 0, normal=direction,
                             normal_force=normal_force, friction_force=friction, force=normal_part + friction,
                             energy=float(np.sum(energy)), dissipation=float(np.sum(loss)))
        return state, local

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`BodyLoad.generalized_force`."""
        state, local = self._evaluate(zeta, zeta_dot)
        if not state.active.any():
            return np.zeros(self.body.n_coordinates)
        return station_generalized_force(self.body, zeta[2], local, state.force)

    def check_start(self, zeta: np.ndarray) -> None:
        """Refuse a start with a station inside the substrate (beyond half the contact radius, or through it).

        Parameters
        ----------
        zeta : ndarray, shape (3 + m,)
        """
        points, _, _ = station_motion(self.body, zeta, np.zeros_like(zeta))
        signed, _ = self._project(points)
        depth = self.radius - signed
        j = int(np.argmax(depth))
        if depth[j] > START_INSIDE_FRACTION * self.radius:
            where = "behind the substrate" if signed[j] <= 0.0 else f"{depth[j]:.3g} deep"
            raise ParameterError(
                f"the body starts inside the substrate: station {j} (X1 = {self.body.stations[j]:.4g}) at "
                f"({points[j, 0]:.6g}, {points[j, 1]:.6g}) is {where} (contact radius R = {self.radius:.4g}, "
                f"side={self.contact.side!r}); start it at a distance near R on the {self.contact.side} side")

    def outputs(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> dict:
        """The Solution's contact outputs at the output times.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)

        Returns
        -------
        dict
            ``contact_normal_force`` (T, N), ``contact_force`` (T, N, 2), ``contact_total_force`` (T, 2),
            ``contact_gap`` (T, N), ``contact_energy`` (T,), ``contact_dissipation`` (T,).
        """
        n_times, n = len(zeta), len(self.body.stations)
        motion = [station_motion(self.body, z, zd) for z, zd in zip(zeta, np.nan_to_num(zeta_dot))]
        points = np.concatenate([m[0] for m in motion]).reshape(n_times * n, 2)
        velocities = np.concatenate([m[1] for m in motion]).reshape(n_times * n, 2)
        rows, normal_force, normal_part, friction, gap, energy, loss = self._law(points, velocities)  # all at once
        force = (normal_part + friction).reshape(n_times, n, 2)
        return {"contact_normal_force": normal_force.reshape(n_times, n),
                "contact_force": force,
                "contact_total_force": force.sum(axis=1),
                "contact_gap": gap.reshape(n_times, n),
                "contact_energy": np.bincount(rows // n, energy, minlength=n_times),
                "contact_dissipation": np.bincount(rows // n, loss, minlength=n_times)}

