"""Piecewise polynomial fields with modal parts: what the attachment construction combines.

A field of one kind (u, w or psi) is a polynomial on the beam plus, for each load point c, a polynomial jump
switched on for X1 > c, less a combination of the modal fields. Combinations keep each jump at its own point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ZERO = np.polynomial.Polynomial([0.0])


@dataclass(frozen=True)
class PiecewiseField:
    """``P(X1) + sum_c [X1 > c] D_c(X1 - c) - modal(X1) . coefficients`` (one kind of field: u, w or psi).

    ``jumps`` holds ``(c, D_c)`` for every cut c the field has a kink at: a combination of fields of several
    load points keeps each point's jump at its own cut.
    """

    left: np.polynomial.Polynomial
    jumps: tuple
    coefficients: np.ndarray

    @classmethod
    def at(cls, left, jump, cut: float, coefficients) -> PiecewiseField:
        """The field ``left + [X1 > cut] jump(X1 - cut) - modal . coefficients``.

        Parameters
        ----------
        left, jump : numpy.polynomial.Polynomial
        cut : float
        coefficients : ndarray

        Returns
        -------
        PiecewiseField
        """
        return cls(left, ((float(cut), jump),), np.asarray(coefficients, dtype=float))

    def __call__(self, x: np.ndarray, derivative: int, modal) -> np.ndarray:
        values = (self.left.deriv(derivative) if derivative else self.left)(x)
        for cut, jump in self.jumps:
            values = values + np.where(x > cut, (jump.deriv(derivative) if derivative else jump)(x - cut), 0.0)
        return values - modal(x, derivative) @ self.coefficients

    def combine(self, scale: float, other: PiecewiseField) -> PiecewiseField:
        """``self - scale * other``.

        Parameters
        ----------
        scale : float
        other : PiecewiseField

        Returns
        -------
        PiecewiseField
        """
        jumps = dict(self.jumps)
        for cut, jump in other.jumps:
            jumps[cut] = jumps.get(cut, ZERO) - scale * jump
        return PiecewiseField(self.left - scale * other.left, tuple(sorted(jumps.items(), key=lambda j: j[0])),
                               self.coefficients - scale * other.coefficients)

    def scaled(self, factor: float) -> PiecewiseField:
        """``factor * self``.

        Parameters
        ----------
        factor : float

        Returns
        -------
        PiecewiseField
        """
        return PiecewiseField(self.left * factor, tuple((c, j * factor) for c, j in self.jumps),
                               self.coefficients * factor)

    def shifted(self, polynomial: np.polynomial.Polynomial) -> PiecewiseField:
        """``self + polynomial`` on the whole beam.

        Parameters
        ----------
        polynomial : numpy.polynomial.Polynomial

        Returns
        -------
        PiecewiseField
        """
        return PiecewiseField(self.left + polynomial, self.jumps, self.coefficients)

    def with_coefficients(self, coefficients: np.ndarray) -> PiecewiseField:
        """The same polynomial pieces with other modal ``coefficients``.

        Parameters
        ----------
        coefficients : ndarray

        Returns
        -------
        PiecewiseField
        """
        return PiecewiseField(self.left, self.jumps, np.asarray(coefficients, dtype=float))
