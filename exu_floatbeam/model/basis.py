"""The basis protocol: what the discrete body and both engines need of the elastic fields' basis.

The deformation relative to the floating frame is ``u = ubar . a``,
``w = wbar . b``, ``psi = psibar . c`` (paper Sec. 4) with separate amplitude
vectors ``q = (a, b, c)`` whose sizes ``(n_u, n_w, n_psi)`` may differ
(:class:`FieldLayout`). A :class:`Basis` evaluates the three families of
fields and their X1-derivatives at any stations; from them the body forms
every inertia coupling with the rigid motions itself (the fields need not be
mass-orthogonal to the rigid motions), and :meth:`Basis.reduced_stiffness`
forms the paper's ``Kbar``.

A :class:`BasisFamily` is the variant a :class:`~exu_floatbeam.Scenario` names
(``basis="free_free"``): it builds the basis for a beam and a number of modes.
A concrete :class:`Basis` instance may be given instead; it must have been
built for the scenario's beam.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ParameterError
from .quadrature import piecewise_gauss_legendre
from .variants import Variant

if TYPE_CHECKING:
    from ..parameters import BeamParameters


@dataclass(frozen=True)
class FieldLayout:
    """Where the amplitudes of each field sit in ``q = (a, b, c)``.

    Attributes
    ----------
    n_u, n_w, n_psi : int
        Amplitudes of the axial, transverse and section-rotation fields.
    """

    n_u: int
    n_w: int
    n_psi: int

    @property
    def size(self) -> int:
        """``n_u + n_w + n_psi``, the number of elastic coordinates."""
        return self.n_u + self.n_w + self.n_psi

    @property
    def u(self) -> slice:
        """Slice of the axial amplitudes a in q."""
        return slice(0, self.n_u)

    @property
    def w(self) -> slice:
        """Slice of the transverse amplitudes b in q."""
        return slice(self.n_u, self.n_u + self.n_w)

    @property
    def psi(self) -> slice:
        """Slice of the rotation amplitudes c in q."""
        return slice(self.n_u + self.n_w, self.size)


class Basis(abc.ABC):
    """A basis of the elastic fields u, w, psi (the basis protocol; subclass it for your own).

    Subclasses set ``alpha1``, ``alpha2`` (the beam's numbers it was built for),
    ``n_modes`` (the n of the Scenario it serves) and ``layout``, and implement
    :meth:`u`, :meth:`w` and :meth:`psi`. :meth:`reduced_stiffness` and
    :meth:`default_station_count` have defaults that a subclass may override.
    """

    alpha1: float
    alpha2: float
    n_modes: int
    layout: FieldLayout

    @abc.abstractmethod
    def u(self, x, derivative: int = 0) -> np.ndarray:
        """Axial fields ``ubar_k`` (or an X1-derivative) at ``x``.

        Parameters
        ----------
        x : array_like, shape (m,)
            Material coordinates X1 (nondimensional, the beam is 0 <= X1 <= 1).
        derivative : {0, 1, 2}
            Order of the X1-derivative.

        Returns
        -------
        ndarray, shape (m, n_u)
        """

    @abc.abstractmethod
    def w(self, x, derivative: int = 0) -> np.ndarray:
        """Transverse fields ``wbar_k``, shape (m, n_w); see :meth:`u`.

        Parameters
        ----------
        x : array_like, shape (m,)
            Material coordinates X1.
        derivative : {0, 1, 2}
            Order of the X1-derivative.

        Returns
        -------
        ndarray, shape (m, n_w)
        """

    @abc.abstractmethod
    def psi(self, x, derivative: int = 0) -> np.ndarray:
        """Section-rotation fields ``psibar_k``, shape (m, n_psi); see :meth:`u`.

        Parameters
        ----------
        x : array_like, shape (m,)
            Material coordinates X1.
        derivative : {0, 1, 2}
            Order of the X1-derivative.

        Returns
        -------
        ndarray, shape (m, n_psi)
        """

    def matches(self, beam: BeamParameters) -> bool:
        """True when the basis was built for ``beam``'s alpha1 and alpha2.

        Parameters
        ----------
        beam : BeamParameters

        Returns
        -------
        bool
        """
        return bool(np.isclose(self.alpha1, beam.alpha1, rtol=1e-12)
                    and np.isclose(self.alpha2, beam.alpha2, rtol=1e-12))

    def kinks(self) -> tuple[float, ...]:
        """Material coordinates in (0, 1) where a derivative of the fields jumps (none by default).

        The integrals over the fields (:meth:`reduced_stiffness`, the exact-strain law) split their
        Gauss-Legendre rule there.

        Returns
        -------
        tuple of float
        """
        return ()

    def default_station_count(self) -> int:
        """Gauss-Lobatto stations that integrate the products of the fields to ~1e-13 (``10 + 6 n_modes``).

        Returns
        -------
        int
        """
        return 10 + 6 * self.n_modes

    def reduced_stiffness(self, n_quadrature: int | None = None) -> np.ndarray:
        """The paper's ``Kbar`` (Sec. 4) for the amplitudes (a, b, c), shape (size, size).

        ``aa: alpha1 int u'u'``, ``bb: int w'w'``, ``bc: -int w' psi``,
        ``cc: alpha1 alpha2 int psi'psi' + int psi psi``, by Gauss-Legendre
        quadrature (``64 + 16 n_modes`` points unless given, on each piece between the :meth:`kinks`).

        Parameters
        ----------
        n_quadrature : int, optional
            Quadrature points on [0, 1].

        Returns
        -------
        ndarray, shape (size, size)
        """
        nq = n_quadrature or 64 + 16 * self.n_modes
        x, wq = piecewise_gauss_legendre(nq, self.kinks())
        a1, a2, lay = self.alpha1, self.alpha2, self.layout
        du, dw = self.u(x, 1), self.w(x, 1)
        p, dp = self.psi(x), self.psi(x, 1)

        def _inner(f, g):
            return (f * wq[:, None]).T @ g

        k = np.zeros((lay.size, lay.size))
        k[lay.u, lay.u] = a1 * _inner(du, du)
        k[lay.w, lay.w] = _inner(dw, dw)
        k[lay.w, lay.psi] = -_inner(dw, p)
        k[lay.psi, lay.w] = -_inner(p, dw)
        k[lay.psi, lay.psi] = a1 * a2 * _inner(dp, dp) + _inner(p, p)
        return 0.5 * (k + k.T)

    def check(self, beam: BeamParameters, n_modes: int | None = None) -> Basis:
        """Raise a ParameterError unless the basis fits ``beam`` (and ``n_modes``) and its fields have its layout.

        Parameters
        ----------
        beam : BeamParameters
        n_modes : int, optional
            The scenario's modes per field.

        Returns
        -------
        Basis
            ``self``.
        """
        if not self.matches(beam):
            raise ParameterError(
                f"basis was built for alpha1={self.alpha1}, alpha2={self.alpha2}, n={self.n_modes}; "
                f"expected alpha1={beam.alpha1}, alpha2={beam.alpha2}" + (f", n={n_modes}" if n_modes else ""))
        if n_modes is not None and self.n_modes != n_modes:
            raise ParameterError(f"basis was built for n={self.n_modes} modes per field, the scenario has "
                                 f"n_modes={n_modes}")
        probe = np.array([0.0, 0.5, 1.0])
        for field, count in (("u", self.layout.n_u), ("w", self.layout.n_w), ("psi", self.layout.n_psi)):
            for derivative in (0, 1):
                values = np.asarray(getattr(self, field)(probe, derivative))
                if values.shape != (3, count) or not np.all(np.isfinite(values)):
                    raise ParameterError(f"basis.{field}(x, {derivative}) must return finite values of shape "
                                         f"(len(x), {count}) for its layout, got shape {values.shape}")
        return self


def check_derivative(derivative) -> int:
    """The X1-derivative order of a field evaluation, 0, 1 or 2.

    Parameters
    ----------
    derivative : int

    Returns
    -------
    int
    """
    if isinstance(derivative, bool) or derivative not in (0, 1, 2):
        raise ParameterError(f"derivative must be 0, 1 or 2, got {derivative!r}")
    return int(derivative)


def check_stations(x) -> np.ndarray:
    """Material coordinates as a 1-D array of finite X1 values.

    Parameters
    ----------
    x : array_like, shape (m,)

    Returns
    -------
    ndarray, shape (m,)
    """
    arr = np.atleast_1d(np.asarray(x, dtype=float))
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ParameterError(f"x must be a 1-D array of finite X1 values, got shape {arr.shape}")
    return arr


class BasisFamily(Variant):
    """How a Scenario's basis is built from its beam and number of modes (``Scenario(basis=...)``)."""

    _registry: ClassVar[dict] = {}

    @abc.abstractmethod
    def build(self, beam: BeamParameters, n_modes: int) -> Basis:
        """The basis for ``beam`` with ``n_modes`` modes per field.

        Parameters
        ----------
        beam : BeamParameters
        n_modes : int

        Returns
        -------
        Basis
        """


class GivenBasis(BasisFamily):
    """A concrete :class:`Basis` passed by the user (``Scenario(basis=my_basis)``); checked against the beam.

    Parameters
    ----------
    basis : Basis
    """

    name = "custom"
    listed = False          # not a name a user can give: it wraps an object

    def __init__(self, basis: Basis):
        if not isinstance(basis, Basis):
            raise ParameterError(f"basis must be a Basis, got {type(basis).__name__}")
        self.basis = basis

    def _parameters(self) -> dict:
        return {"basis": self.basis}

    def to_dict(self) -> dict:
        """``{"name": "custom", "type": class name}``: a user's basis object cannot be rebuilt from a file.

        Returns
        -------
        dict
        """
        return {"name": self.name, "type": type(self.basis).__name__}

    def build(self, beam: BeamParameters, n_modes: int) -> Basis:
        """The given basis after :meth:`Basis.check` against ``beam`` and ``n_modes``.

        Parameters
        ----------
        beam : BeamParameters
        n_modes : int

        Returns
        -------
        Basis
        """
        return self.basis.check(beam, n_modes)


def resolve_basis(value) -> BasisFamily:
    """A Scenario's ``basis`` argument as a :class:`BasisFamily` (a name, a family or a :class:`Basis`).

    Parameters
    ----------
    value : str, dict, BasisFamily or Basis

    Returns
    -------
    BasisFamily
    """
    if isinstance(value, Basis):
        return GivenBasis(value)
    if isinstance(value, dict) and value.get("name") == GivenBasis.name:
        raise ParameterError(f"basis {value!r} was a user's {value.get('type', 'Basis')} object, which cannot be "
                             f"rebuilt from a file; pass the basis object itself")
    return BasisFamily.resolve("basis", value)
