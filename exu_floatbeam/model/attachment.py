"""Attachment fields: the free-free basis plus the static responses to point loads (``basis="attachment"``).

A force and a moment at a free end are what free-free modes represent worst:
every mode has zero bending moment and zero shear there, so a truncated
free-free basis converges only like 1/n under the head feedback. The
attachment basis adds, per load point X_a (the head by default), the
inertia-relief static response of the free-free beam to a unit axial force, a
unit transverse force and a unit moment at X_a:

* the rigid-body accelerations balance the load: a = F, and about the centre of
  mass ``alpha = (M + F (X_a - 1/2)) / (1/12 + alpha2)``; their inertia is the
  distributed load ``q = -(a + alpha (X1 - 1/2))`` and moment ``m = -alpha2 alpha``;
* shear ``V = w' - psi`` and moment ``M = alpha1 alpha2 psi'`` obey ``V' = -q``,
  ``M' + V = -m`` with free ends and jumps ``-F``, ``-M`` at X_a; the axial force
  ``N = alpha1 u'`` obeys ``N' = a_u`` with a jump ``-F_u``;
* the fields are polynomials on [0, X_a] and [X_a, 1] (degree 2 for u, 5 for w,
  4 for psi), exact closed forms.

Every extra field is orthonormalized, in its own kind's inner product, jointly
against the modal fields of its kind, the rigid motions and the extra fields
before it (Gram-Schmidt, twice): w against {1, X1}, psi against {1}, u against
{1}. Without that the extras nearly span the rigid rotation and the FFRF mass
matrix becomes ill-conditioned (condition 1.6e6 for ``krylov`` at n = 8, 2.8e8
at order 3); with it the condition stays below 61 for orders 1 to 3 and n up to
12. Because the rotation's psi = 1 part is then missing from the span, a
uniform psi field (orthogonalized against the modal psi fields) is added once:
the span still contains the exact static response to a head moment. The
layout is therefore ``n + 2 order`` w-, ``n + 2 order + 1`` psi- and
``axial_modes n + order (+ 1)`` u-amplitudes.

Two enrichments close most of what remains against a geometrically exact mesh
(docs/validation.md):

* **Krylov fields** (``order`` > 1, load-dependent Ritz vectors): the static
  response to the inertia load of the previous field, ``K phi_{k+1} = M phi_k``
  with inertia relief (``q = w_k``, ``m = alpha2 psi_k``, ``p = u_k``). A step in a
  point load excites the whole spectrum; these fields follow its dynamic
  response far better than more modes do. Only at the ends (X_a = 0 or 1), where
  the fields are single polynomials.
* **Free-end axial fields**: every axial mode and the head's axial attachment
  have ``u' = 0`` at the free tail, but a bent free end needs ``u' = -w'^2 / 2``
  there (it foreshortens without stretching); with the exact strains the basis
  otherwise stretches the tail spuriously, an error quadratic in the deformation
  that grows in time. The axial attachment of a free end (an end that is not a
  load point) has that end slope.

Fields that the earlier ones already span (their new part below ``1e-10`` of
their size) are dropped, so the basis stays well posed as n grows; the
layout is then what :attr:`AttachmentBasis.layout` says. The axial field gets
``axial_modes x n`` free-free modes (axial modes are cheap and a step in the
head's axial force is a wave that needs them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._validate import finite_float, integer
from ..errors import ParameterError
from .basis import Basis, BasisFamily, FieldLayout, check_derivative, check_stations
from .modes import modal_basis
from .quadrature import piecewise_gauss_legendre

if TYPE_CHECKING:
    from ..parameters import BeamParameters

_QUADRATURE_POINTS = 120     # Gauss-Legendre points per piece for the inner products of the construction
_X = np.polynomial.Polynomial([0.0, 1.0])


# Piecewise polynomial fields with modal parts, what the construction combines: a field of one kind (u, w or psi) is
# a polynomial on the beam plus, for each load point c, a polynomial jump switched on for X1 > c, less a combination
# of the modal fields. Combinations keep each jump at its own point.
_ZERO = np.polynomial.Polynomial([0.0])


@dataclass(frozen=True)
class _PiecewiseField:
    """``P(X1) + sum_c [X1 > c] D_c(X1 - c) - modal(X1) . coefficients`` (one kind of field: u, w or psi).

    ``jumps`` holds ``(c, D_c)`` for every cut c the field has a kink at: a combination of fields of several
    load points keeps each point's jump at its own cut.
    """

    left: np.polynomial.Polynomial
    jumps: tuple
    coefficients: np.ndarray

    @classmethod
    def at(cls, left, jump, cut: float, coefficients) -> _PiecewiseField:
        """The field ``left + [X1 > cut] jump(X1 - cut) - modal . coefficients``.

        Parameters
        ----------
        left, jump : numpy.polynomial.Polynomial
        cut : float
        coefficients : ndarray

        Returns
        -------
        _PiecewiseField
        """
        return cls(left, ((float(cut), jump),), np.asarray(coefficients, dtype=float))

    def __call__(self, x: np.ndarray, derivative: int, modal) -> np.ndarray:
        values = (self.left.deriv(derivative) if derivative else self.left)(x)
        for cut, jump in self.jumps:
            values = values + np.where(x > cut, (jump.deriv(derivative) if derivative else jump)(x - cut), 0.0)
        return values - modal(x, derivative) @ self.coefficients

    def combine(self, scale: float, other: _PiecewiseField) -> _PiecewiseField:
        """``self - scale * other``.

        Parameters
        ----------
        scale : float
        other : _PiecewiseField

        Returns
        -------
        _PiecewiseField
        """
        jumps = dict(self.jumps)
        for cut, jump in other.jumps:
            jumps[cut] = jumps.get(cut, _ZERO) - scale * jump
        return _PiecewiseField(self.left - scale * other.left, tuple(sorted(jumps.items(), key=lambda j: j[0])),
                               self.coefficients - scale * other.coefficients)

    def scaled(self, factor: float) -> _PiecewiseField:
        """``factor * self``.

        Parameters
        ----------
        factor : float

        Returns
        -------
        _PiecewiseField
        """
        return _PiecewiseField(self.left * factor, tuple((c, j * factor) for c, j in self.jumps),
                               self.coefficients * factor)

    def shifted(self, polynomial: np.polynomial.Polynomial) -> _PiecewiseField:
        """``self + polynomial`` on the whole beam.

        Parameters
        ----------
        polynomial : numpy.polynomial.Polynomial

        Returns
        -------
        _PiecewiseField
        """
        return _PiecewiseField(self.left + polynomial, self.jumps, self.coefficients)

    def with_coefficients(self, coefficients: np.ndarray) -> _PiecewiseField:
        """The same polynomial pieces with other modal ``coefficients``.

        Parameters
        ----------
        coefficients : ndarray

        Returns
        -------
        _PiecewiseField
        """
        return _PiecewiseField(self.left, self.jumps, np.asarray(coefficients, dtype=float))


def _quadrature(cuts):
    """Gauss-Legendre points and weights on [0, 1], split at the ``cuts`` (the fields' kinks)."""
    return piecewise_gauss_legendre(_QUADRATURE_POINTS, cuts)


def point_load_fields(beam: BeamParameters, point: float):
    """The inertia-relief static responses to unit loads at ``point`` (see the module docstring).

    Parameters
    ----------
    beam : BeamParameters
    point : float
        The load point X_a, 0 <= X_a <= 1.

    Returns
    -------
    axial : tuple of Polynomial
        ``(left, jump)`` of u for a unit axial force.
    transverse : list of tuple
        For a unit transverse force and a unit moment: ``(w_left, w_jump, psi_left, psi_jump)``.
    """
    a1, a2, c = beam.alpha1, beam.alpha2, point
    y = _X                                    # the jump polynomials are in y = X1 - c
    axial = (_X ** 2 / (2.0 * a1), -y / a1)              # N = alpha1 u' = X1 - [X1 > X_a]
    transverse = []
    for force, moment in ((1.0, 0.0), (0.0, 1.0)):
        alpha = (moment + force * (c - 0.5)) / (1.0 / 12.0 + a2)
        shear = force * _X + alpha * (_X ** 2 / 2.0 - _X / 2.0)
        bending = -(shear.integ() - a2 * alpha * _X)                            # M = -int (V + m), m = -a2 alpha
        psi_left = (bending / (a1 * a2)).integ()
        psi_jump = (force * y ** 2 / 2.0 - moment * y) / (a1 * a2)
        w_left = (shear + psi_left).integ()
        w_jump = -force * y + (force * y ** 3 / 6.0 - moment * y ** 2 / 2.0) / (a1 * a2)
        transverse.append((w_left, w_jump, psi_left, psi_jump))
    return axial, transverse




def _point_sequence(beam, point: float, order: int):
    """The axial fields and the (w_left, w_jump, psi_left, psi_jump, cut) tuples of a load point.

    ``order`` is the Krylov depth.
    """
    axial, transverse = point_load_fields(beam, point)
    u_fields = [_PiecewiseField.at(axial[0], axial[1], point, np.zeros(0))]
    pairs = [(wl, wj, pl, pj, point) for wl, wj, pl, pj in transverse]
    last_u, last = axial[0], [(wl, pl) for wl, _, pl, _ in transverse]
    for _ in range(order - 1):           # at the ends the fields are single polynomials (no jump)
        last_u = distributed_load_response(beam, _ZERO, _ZERO, last_u)[0]
        u_fields.append(_PiecewiseField.at(last_u, _ZERO, point, np.zeros(0)))
        last = [distributed_load_response(beam, w, beam.alpha2 * p, _ZERO)[1:] for w, p in last]
        pairs += [(w, _ZERO, p, _ZERO, point) for w, p in last]
    return u_fields, pairs


def _less_mean(u: _PiecewiseField, x, wq, n_axial: int) -> _PiecewiseField:
    """An axial field less its mean (a constant u is the rigid translation along e1)."""
    def _no_modal(x_, d):
        return np.zeros((len(x_), n_axial))
    f = u.with_coefficients(np.zeros(n_axial))
    return f.shifted(np.polynomial.Polynomial([-(wq @ f(x, 0, _no_modal))]))


def _rigid_free(beam, w: _PiecewiseField, psi: _PiecewiseField, x, wq, no_modal):
    """The pair (w, psi) less its mass-weighted projection on the rigid translation and rotation."""
    a2 = beam.alpha2
    rigid = [(np.ones_like(x), np.zeros_like(x)), (x - 1.0, np.ones_like(x))]
    gram = np.array([[wq @ (ri[0] * rj[0] + a2 * ri[1] * rj[1]) for rj in rigid] for ri in rigid])
    wv, pv = w(x, 0, no_modal), psi(x, 0, no_modal)
    c = np.linalg.solve(gram, [wq @ (r[0] * wv + a2 * r[1] * pv) for r in rigid])
    return (w.shifted(-c[0] - c[1] * (_X - 1.0)), psi.shifted(np.polynomial.Polynomial([-c[1]])))


_DEFLATION = 1e-10    # a field whose part outside the span so far is below this fraction of its size is dropped


def _orthonormal(fields, modal, weight: float, x, wq, rigid=(), previous=()):
    """Gram-Schmidt (twice) of ``fields`` against the modal fields, the ``rigid`` polynomials, ``previous`` and
    each other.

    The inner product is ``weight int f g``. Fields already spanned (see :data:`_DEFLATION`) are dropped.
    """
    sqrt_w = np.sqrt(wq)
    n_modal = modal(x[:1], 0).shape[1]
    g = sqrt_w[:, None] * np.column_stack([modal(x, 0)] + [r(x) for r in rigid])
    out = list(previous)
    for f in fields:
        size = np.sqrt(weight * (wq @ f(x, 0, modal) ** 2))
        for _ in range(2):
            fit = np.linalg.lstsq(g, sqrt_w * f(x, 0, modal), rcond=None)[0]
            f = f.with_coefficients(f.coefficients + fit[:n_modal])
            for c, r in zip(fit[n_modal:], rigid):
                f = f.shifted(-c * r)
            for e in out:
                f = f.combine(weight * (wq @ (f(x, 0, modal) * e(x, 0, modal))), e)
        norm = np.sqrt(weight * (wq @ f(x, 0, modal) ** 2))
        if norm > _DEFLATION * size:
            out.append(f.scaled(1.0 / norm))
    return out[len(previous):]


def distributed_load_response(beam: BeamParameters, q, m, p):
    """The inertia-relieved static response of the free-free beam to polynomial distributed loads.

    Parameters
    ----------
    beam : BeamParameters
    q, m, p : numpy Polynomial
        Transverse load, distributed moment and axial load per unit length on [0, 1].

    Returns
    -------
    u, w, psi : numpy Polynomial
        The fields (up to rigid motions).
    """
    a1, a2 = beam.alpha1, beam.alpha2
    a = q.integ(lbnd=0.0)(1.0)
    alpha = ((q * (_X - 0.5)).integ(lbnd=0.0)(1.0) + m.integ(lbnd=0.0)(1.0)) / (1.0 / 12.0 + a2)
    shear = -(q - a - alpha * (_X - 0.5)).integ(lbnd=0.0)                        # V' = -q, relieved
    bending = -(shear + m - a2 * alpha).integ(lbnd=0.0)                           # M' = -V - m
    psi = (bending / (a1 * a2)).integ(lbnd=0.0)
    w = (shear + psi).integ(lbnd=0.0)
    normal = -(p - p.integ(lbnd=0.0)(1.0)).integ(lbnd=0.0)                         # N' = -p, relieved
    return (normal / a1).integ(lbnd=0.0), w, psi


class AttachmentBasis(Basis):
    """The free-free modes plus the attachment fields of point loads (build with :class:`Attachment`).

    Parameters
    ----------
    beam : BeamParameters
    n_modes : int
        Free-free modes per field (>= 1).
    points : sequence of float
        Load points X_a in [0, 1] (default the head, 1.0).
    order : int
        Krylov depth of each point load's fields at an end (1: the static attachments only).
    axial_modes : int
        Free-free axial modes per bending mode: ``axial_modes * n_modes`` of them.
    free_end_axial : bool
        Add the axial attachment of each free end that is not a load point (its end slope).
    """

    def __init__(self, beam: BeamParameters, n_modes: int, points=(1.0,), order: int = 1, axial_modes: int = 1,
                 free_end_axial: bool = False):
        self.n_modes = integer("n_modes", n_modes, 1)
        self.points = _check_points(points)
        self.order = integer("order", order, 1, 6)
        self.alpha1, self.alpha2 = beam.alpha1, beam.alpha2
        self.modes = modal_basis(beam, self.n_modes)
        self.axial = modal_basis(beam, self.n_modes * integer("axial_modes", axial_modes, 1, 8))
        x, wq = _quadrature(self.points)
        axial, pairs = [], []
        for c in self.points:
            u_fields, transverse = _point_sequence(beam, c, self.order if c in (0.0, 1.0) else 1)
            axial += u_fields
            pairs += transverse
        if free_end_axial:       # N = X1 - [X1 > end] on the whole beam: X1 at the tail's field, X1 - 1 ...
            for end in (0.0, 1.0):
                if end not in self.points:
                    left, jump = point_load_fields(beam, end)[0]
                    axial.append(_PiecewiseField.at(left + jump if end == 0.0 else left, _ZERO, 1.0, np.zeros(0)))
        self._u = _orthonormal([_less_mean(u, x, wq, self.axial.n) for u in axial], self.axial.u, 1.0, x, wq)
        zero = np.zeros(self.n_modes)
        pairs = [_rigid_free(beam, _PiecewiseField.at(wl, wj, c, zero), _PiecewiseField.at(pl, pj, c, zero), x, wq,
                             self._no_modal) for wl, wj, pl, pj, c in pairs]
        one = np.polynomial.Polynomial([1.0])
        self._w = _orthonormal([w for w, _ in pairs], self.modes.w, 1.0, x, wq, rigid=(one, _X))
        self._psi = _orthonormal([s for _, s in pairs], self.modes.psi, beam.alpha2, x, wq, rigid=(one,))
        if pairs:                # the uniform shear psi = 1 that the lines above took out, once
            shear = _PiecewiseField.at(one, _ZERO, 1.0, np.zeros(self.n_modes))
            self._psi += _orthonormal([shear], self.modes.psi, beam.alpha2, x, wq, previous=self._psi)
        self.layout = FieldLayout(self.axial.n + len(self._u), self.n_modes + len(self._w),
                                  self.n_modes + len(self._psi))

    def _no_modal(self, x, d):
        return np.zeros((len(x), self.n_modes))

    def kinks(self) -> tuple[float, ...]:
        """The interior load points: the fields' derivatives jump there (shear and bending moment do).

        Returns
        -------
        tuple of float
        """
        return tuple(p for p in self.points if 0.0 < p < 1.0)

    def default_station_count(self) -> int:
        """``4 (n_modes + order) + 4`` for load points at the ends: the fewest stations that integrate the
        products of the fields to the round-off of their evaluation (Krylov, order 2: 6e-10 of the modal mass at
        n = 4, 1e-7 at n = 8, against 300 stations; attachment, order 1: below 1e-11; bench/bench_accuracy.py
        ``--quadrature``). With an interior load point the fields have a kink there, across which the station sums
        converge only like ``h^2``: then ``10 + 6 (n_modes + 2 order)``.

        Returns
        -------
        int
        """
        smooth = 4 * (self.n_modes + self.order) + 4
        return max(smooth, 10 + 6 * (self.n_modes + 2 * self.order)) if self.kinks() else smooth

    def _fields(self, modal, extra, x, derivative):
        x = check_stations(x)
        d = check_derivative(derivative)
        return np.column_stack([modal(x, d)] + [f(x, d, modal) for f in extra])

    def u(self, x, derivative: int = 0) -> np.ndarray:
        """See :meth:`Basis.u`."""
        return self._fields(self.axial.u, self._u, x, derivative)

    def w(self, x, derivative: int = 0) -> np.ndarray:
        """See :meth:`Basis.w`."""
        return self._fields(self.modes.w, self._w, x, derivative)

    def psi(self, x, derivative: int = 0) -> np.ndarray:
        """See :meth:`Basis.psi`."""
        return self._fields(self.modes.psi, self._psi, x, derivative)


def _check_points(points) -> tuple[float, ...]:
    if isinstance(points, (int, float)):
        points = (points,)
    values = tuple(finite_float(f"points[{i}]", p) for i, p in enumerate(points))
    if not values:
        raise ParameterError("points must name at least one load point X_a in [0, 1], got none")
    bad = [p for p in values if not 0.0 <= p <= 1.0]
    if bad:
        raise ParameterError(f"attachment points must lie in [0, 1] (X1 along the body, 1 = head), got {bad}")
    if len(set(values)) != len(values):
        raise ParameterError(f"attachment points must be distinct, got {list(values)}")
    return values


@dataclass(frozen=True, eq=False)
class Attachment(BasisFamily):
    """``basis="attachment"``: free-free modes plus the attachment fields of loads at ``points`` (the head).

    Parameters
    ----------
    points : tuple of float
        Load points X_a in [0, 1].
    order : int
        Krylov depth at the ends (1: the static attachment fields only).
    axial_modes : int
        Free-free axial modes per bending mode.
    free_end_axial : bool
        Add the axial attachment of each free end that is not a load point.
    """

    name = "attachment"
    points: tuple = (1.0,)
    order: int = 1
    axial_modes: int = 1
    free_end_axial: bool = False

    def __post_init__(self):
        object.__setattr__(self, "points", _check_points(self.points))
        integer("order", self.order, 1, 6)
        integer("axial_modes", self.axial_modes, 1, 8)
        if not isinstance(self.free_end_axial, bool):
            raise ParameterError(f"free_end_axial must be True or False, got {self.free_end_axial!r}")

    def build(self, beam: BeamParameters, n_modes: int) -> AttachmentBasis:
        """The attachment basis of ``beam``.

        Parameters
        ----------
        beam : BeamParameters
        n_modes : int
            Free-free modes per field.

        Returns
        -------
        AttachmentBasis
        """
        return AttachmentBasis(beam, n_modes, self.points, self.order, self.axial_modes, self.free_end_axial)

    def to_dict(self):
        """The name, with the parameters that differ from the family's defaults.

        Returns
        -------
        str or dict
        """
        defaults = type(self)()
        changed = {k: (list(v) if isinstance(v, tuple) else v) for k, v in self._parameters().items()
                   if v != getattr(defaults, k)}
        return {"name": self.name, **changed} if changed else self.name


@dataclass(frozen=True, eq=False)
class Krylov(Attachment):
    """``basis="krylov"``: the attachment basis enriched as the fine-beam comparison recommends.

    The head's attachment fields with one more Krylov (load-dependent Ritz) field per load (``order=2``),
    ``2 n`` axial modes and the free tail's axial end slope: against a 64-element geometrically exact mesh
    about 50x more accurate than the paper's free-free basis at n = 4 (docs/validation.md). A deeper
    sequence (``order=3``) is well conditioned too (mass-matrix condition 48) but at n = 8 no more
    accurate than ``order=2`` (6.0e-5 against 5.0e-5) for half again the coordinates.

    Parameters
    ----------
    points : tuple of float
    order : int
    axial_modes : int
    free_end_axial : bool
        As for :class:`Attachment`, with the defaults above.
    """

    name = "krylov"
    order: int = 2
    axial_modes: int = 2
    free_end_axial: bool = True
