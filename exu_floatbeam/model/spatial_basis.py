"""The spatial beam's elastic fields: six families with separate amplitudes, composed of planar bases.

Relative to the floating frame (body axes e1 along the undeformed axis, e2, e3 the section's symmetry axes) the
deformation of the spatial Timoshenko beam is

    axis point:        (X1 - 1 + u, w2, w3)
    section rotation:  theta_s = (phi, -psi3, psi2)     (about e1, e2, e3)

with six fields, each a combination of its own basis functions and amplitudes,
``q = (a, b2, c2, b3, c3, f)`` (:class:`SpatialFieldLayout`): the axial ``u``; the bending of the e1-e2 plane,
``w2`` (along e2) and ``psi2`` (the section's rotation about e3: the planar model's ``w`` and ``psi``); the
bending of the e1-e3 plane, ``w3`` (along e3) and ``psi3`` (the section's rotation about -e2, so that the plane's
shear strain is ``w3' - psi3`` like the first plane's ``w2' - psi2``); the twist ``phi`` about e1. A material
point ``(X1, X2, X3)`` of the section then sits at the body-frame position

    ubar = (X1 - 1 + u - X2 psi2 - X3 psi3,  X2 + w2 - X3 phi,  X3 + w3 + X2 phi)

(the section turned by theta_s to first order, as in the planar FFRF kinematics). The linear strain energy is

    U = 1/2 int [alpha1 u'^2 + (w2' - psi2)^2 + alpha1 alpha2 psi2'^2 + (w3' - psi3)^2 + alpha1 alpha3 psi3'^2
                 + alpha_t phi'^2] dX1.

Each plane's pair is the planar beam's bending problem with that plane's ``alpha``, and torsion is the axial
problem ``alpha_p phi_tt = alpha_t phi''`` (``alpha_p = alpha2 + alpha3``) with the same free ends, so a spatial
basis is composed of two planar bases (:class:`~exu_floatbeam.model.basis.Basis`, any family: free-free,
attachment, Krylov, curvature), one built for each plane's beam: the first gives u, w2, psi2 and, scaled by
``1/sqrt(alpha_p)`` (the kinetic-energy normalization ``int alpha_p phi^2 = 1``), the twist fields from its
axial fields; the second gives w3 and psi3. For the free-free family these are the free-free modes of the
spatial beam (:mod:`~exu_floatbeam.model.spatial_modes`); the attachment fields of an axial head force are
those of a torsional head moment.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._validate import instance, integer
from ..errors import ParameterError
from .basis import Basis, BasisFamily, check_derivative, check_stations, resolve_basis
from .quadrature import piecewise_gauss_legendre

if TYPE_CHECKING:
    from .spatial_beam import SpatialBeamParameters

FIELDS = ("u", "w2", "psi2", "w3", "psi3", "phi")


@dataclass(frozen=True)
class SpatialFieldLayout:
    """Where the amplitudes of each field sit in ``q = (a, b2, c2, b3, c3, f)``.

    Attributes
    ----------
    n_u, n_w2, n_psi2, n_w3, n_psi3, n_phi : int
        Amplitudes of the six fields (:data:`FIELDS` order).
    """

    n_u: int
    n_w2: int
    n_psi2: int
    n_w3: int
    n_psi3: int
    n_phi: int

    @property
    def counts(self) -> tuple[int, ...]:
        """The six counts in :data:`FIELDS` order."""
        return (self.n_u, self.n_w2, self.n_psi2, self.n_w3, self.n_psi3, self.n_phi)

    @property
    def size(self) -> int:
        """The number of elastic coordinates."""
        return sum(self.counts)

    def slice(self, field: str) -> slice:
        """The slice of one field's amplitudes in q.

        Parameters
        ----------
        field : {"u", "w2", "psi2", "w3", "psi3", "phi"}

        Returns
        -------
        slice
        """
        if field not in FIELDS:
            raise ParameterError(f"field must be one of {', '.join(FIELDS)}, got {field!r}")
        k = FIELDS.index(field)
        start = sum(self.counts[:k])
        return slice(start, start + self.counts[k])

    @property
    def planar(self) -> slice:
        """The amplitudes of the planar model's fields u, w2, psi2 (its ``(a, b, c)``), the first in q."""
        return slice(0, self.n_u + self.n_w2 + self.n_psi2)


class SpatialBasis:
    """The six field families of the spatial beam, composed of two planar bases (module docstring).

    Parameters
    ----------
    plane2, plane3 : Basis
        Planar bases built for the beams of the e1-e2 and the e1-e3 plane
        (:meth:`~exu_floatbeam.model.spatial_beam.SpatialBeamParameters.plane`), with the same ``n_modes``.
    polar_inertia : float
        ``alpha2 + alpha3``: the twist fields are ``plane2.u / sqrt(polar_inertia)``.
    torsional_stiffness : float
        ``alpha_t``.
    """

    def __init__(self, plane2: Basis, plane3: Basis, polar_inertia: float, torsional_stiffness: float):
        self.plane2, self.plane3 = plane2, plane3
        self.polar_inertia, self.torsional_stiffness = float(polar_inertia), float(torsional_stiffness)
        self.alpha1, self.alpha2, self.alpha3 = plane2.alpha1, plane2.alpha2, plane3.alpha2
        self.n_modes = plane2.n_modes
        l2, l3 = plane2.layout, plane3.layout
        self.layout = SpatialFieldLayout(l2.n_u, l2.n_w, l2.n_psi, l3.n_w, l3.n_psi, l2.n_u)
        self._twist_scale = 1.0 / np.sqrt(self.polar_inertia)

    def matches(self, beam: SpatialBeamParameters) -> bool:
        """True when the basis was built for ``beam`` (its alphas and torsion numbers).

        Parameters
        ----------
        beam : SpatialBeamParameters

        Returns
        -------
        bool
        """
        return bool(self.plane2.matches(beam.plane(2)) and self.plane3.matches(beam.plane(3))
                    and np.isclose(self.polar_inertia, beam.polar_inertia, rtol=1e-12)
                    and np.isclose(self.torsional_stiffness, beam.torsional_stiffness, rtol=1e-12))

    def field(self, name: str, x, derivative: int = 0) -> np.ndarray:
        """One field family (or an X1-derivative) at ``x``.

        Parameters
        ----------
        name : {"u", "w2", "psi2", "w3", "psi3", "phi"}
        x : array_like, shape (k,)
            Material coordinates X1.
        derivative : {0, 1, 2}

        Returns
        -------
        ndarray, shape (k, count of the field)
        """
        x, d = check_stations(x), check_derivative(derivative)
        if name == "u":
            return self.plane2.u(x, d)
        if name == "w2":
            return self.plane2.w(x, d)
        if name == "psi2":
            return self.plane2.psi(x, d)
        if name == "w3":
            return self.plane3.w(x, d)
        if name == "psi3":
            return self.plane3.psi(x, d)
        if name == "phi":
            return self._twist_scale * self.plane2.u(x, d)
        raise ParameterError(f"name must be one of {', '.join(FIELDS)}, got {name!r}")

    def kinks(self) -> tuple[float, ...]:
        """Interior points where a derivative of the fields jumps (both planes').

        Returns
        -------
        tuple of float
        """
        return tuple(sorted(set(self.plane2.kinks()) | set(self.plane3.kinks())))

    def default_station_count(self) -> int:
        """The larger of the two planar bases' station counts.

        Returns
        -------
        int
        """
        return max(self.plane2.default_station_count(), self.plane3.default_station_count())

    def reduced_stiffness(self) -> np.ndarray:
        """``Kbar`` of the linear energy (module docstring), shape (size, size): block diagonal by plane.

        Returns
        -------
        ndarray, shape (size, size)
        """
        lay = self.layout
        k = np.zeros((lay.size, lay.size))
        planar = lay.planar
        k[planar, planar] = self.plane2.reduced_stiffness()
        second = slice(lay.slice("w3").start, lay.slice("psi3").stop)
        k3 = self.plane3.reduced_stiffness()
        k[second, second] = k3[self.plane3.layout.n_u:, self.plane3.layout.n_u:]
        x, wq = piecewise_gauss_legendre(64 + 16 * self.n_modes, self.kinks())
        dphi = self.field("phi", x, 1)
        twist = lay.slice("phi")
        k[twist, twist] = self.torsional_stiffness * (dphi * wq[:, None]).T @ dphi
        return 0.5 * (k + k.T)


def spatial_basis(beam: SpatialBeamParameters, n_modes: int, family="free_free") -> SpatialBasis:
    """The spatial basis of ``beam``: ``family`` (a planar basis family) built for each bending plane.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n_modes : int
        Modes per field (>= 1).
    family : str, dict or BasisFamily
        A planar basis family (``"free_free"``, ``"attachment"``, ``"krylov"``, ``"curvature"`` or its object);
        a concrete planar :class:`~exu_floatbeam.model.basis.Basis` is refused (one is needed per plane).

    Returns
    -------
    SpatialBasis
    """
    from .spatial_beam import SpatialBeamParameters
    instance("beam", beam, SpatialBeamParameters)
    n = integer("n_modes", n_modes, 1)
    if isinstance(family, Basis):
        raise ParameterError("the spatial basis is built for each bending plane from a basis family; got a planar "
                             "Basis object, give its family (e.g. 'free_free' or Krylov())")
    fam = resolve_basis(family)
    if not isinstance(fam, BasisFamily) or fam.name == "custom":
        raise ParameterError(f"family must be a planar basis family, got {family!r}")
    return build_spatial_basis(beam, n, fam)


def build_spatial_basis(beam: SpatialBeamParameters, n: int, family: BasisFamily) -> SpatialBasis:
    """:func:`spatial_basis` of checked arguments (a Scenario's path).

    Parameters
    ----------
    beam : SpatialBeamParameters
    n : int
    family : BasisFamily

    Returns
    -------
    SpatialBasis
    """
    plane2 = family.build(beam.plane(2), n)
    plane3 = plane2 if np.isclose(beam.alpha2, beam.alpha3, rtol=1e-15, atol=0.0) else family.build(beam.plane(3), n)
    return SpatialBasis(plane2, plane3, beam.polar_inertia, beam.torsional_stiffness)
