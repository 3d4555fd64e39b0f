"""Free-free Timoshenko beam modes: the Galerkin basis of the floating beam.

Nondimensional strong form (DESIGN Sec. 3): ``u_tt = alpha1 u''``,
``w_tt = (w' - psi)'``, ``alpha2 psi_tt = alpha1 alpha2 psi'' + (w' - psi)``
on ``0 <= X1 <= 1`` with free ends ``u' = 0``, ``w' - psi = 0``, ``psi' = 0``.

Bending. With ``w, psi ~ exp(lambda xi) exp(i omega t)`` the wave numbers obey
``alpha1 alpha2 L^2 + alpha2 (1 + alpha1) omega^2 L + omega^2 (alpha2 omega^2 - 1) = 0``,
``L = lambda^2``. The root ``L2`` is always negative; ``L1`` is positive below
the cut-off ``omega_c = 1/sqrt(alpha2)`` and negative above it (second spectrum).
Writing the solution with the entire functions ``C_L(xi) = cosh(sqrt(L) xi)`` and
``S_L(xi) = sinh(sqrt(L) xi)/sqrt(L)`` (``C' = L S``, ``S' = C``) keeps every
expression real and continuous through the cut-off, so one bracketing scan
finds the roots of both regimes. Measuring ``xi = X1 - 1/2`` from the middle,
the modes split into symmetric (w even, psi odd) and antisymmetric ones, each
with a 2x2 frequency determinant at ``xi = 1/2``:

    symmetric:      w = A C1 + B C2,        psi = P1 A S1 + P2 B S2
                    D_s = S1 P2 C2 - S2 P1 C1
    antisymmetric:  w = A L1 S1 + B L2 S2,  psi = P1 A C1 + P2 B C2
                    D_a = C1 P2 L2 S2 - C2 P1 L1 S1

with ``P_i = L_i + omega^2`` (never zero for omega > 0). The shear force of each
basis pair is ``-omega^2`` times ``S`` (symmetric) or ``C`` (antisymmetric),
which is how the determinants were obtained. This is the content of Huang (1961)
and Han, Benaroya & Wei (1999) eqs. (77)-(81) in another form; the package's FE
model (:mod:`exu_floatbeam.model.fe`) checks the roots independently.

Axial: ``u_k = sqrt(2) cos(k pi X1)``, ``omega_k = k pi sqrt(alpha1)``.

Normalization: ``int_0^1 (w_i w_j + alpha2 psi_i psi_j) dX1 = delta_ij``
and ``int_0^1 u_i u_j dX1 = delta_ij``; sign: ``w(1) > 0``, ``u(1) > 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from .._validate import instance, integer
from ..errors import ParameterError
from ..parameters import BeamParameters
from .basis import Basis, BasisFamily, FieldLayout, check_derivative, check_stations
from .quadrature import gauss_legendre

# Euler-Bernoulli free-free roots solve cos(a) cosh(a) = 1.
_EB_TOL = 1e-14
# The most frequencies (or modes per field) one call computes: the root scan costs about 8 ms per root (500
# take ~4 s); a body uses far fewer (the paper's beam's FFRF mass matrix is singular beyond 27 modes).
MAX_FREQUENCIES = 500


def _count(name: str, n) -> int:
    """``n`` as an int in [1, MAX_FREQUENCIES]."""
    if integer(name, n, 1) > MAX_FREQUENCIES:
        raise ParameterError(f"{name} must be <= {MAX_FREQUENCIES} (the most frequencies or modes one call "
                             f"computes; ~8 ms each), got {n!r}")
    return int(n)


def euler_bernoulli_roots(n: int) -> np.ndarray:
    """First ``n`` positive roots of ``cos(a) cosh(a) = 1`` (free-free Euler-Bernoulli beam).

    Parameters
    ----------
    n : int
        How many (1 to MAX_FREQUENCIES = 500).

    Returns
    -------
    ndarray, shape (n,)
        ``a_k`` with bending frequencies ``omega_k = a_k^2 sqrt(EI/(rho A l^4))``.
    """
    return _euler_bernoulli_roots(_count("n", n))


def _euler_bernoulli_roots(n: int) -> np.ndarray:
    def _f(a):  # cos a cosh a - 1, scaled by 1/cosh a to stay O(1)
        with np.errstate(over="ignore"):    # 1/cosh a = 0 beyond a ~ 710
            return np.cos(a) - 1.0 / np.cosh(a)

    roots = []
    for k in range(1, n + 1):
        centre = (k + 0.5) * np.pi  # each root lies within pi/2 of (k + 1/2) pi
        roots.append(brentq(_f, centre - 0.5 * np.pi + 1e-9, centre + 0.5 * np.pi - 1e-9, xtol=_EB_TOL, rtol=_EB_TOL))
    return np.array(roots)


def axial_frequencies(beam: BeamParameters, n: int) -> np.ndarray:
    """First ``n`` elastic free-free axial frequencies ``k pi sqrt(alpha1)``, units 1/t_bar.

    Parameters
    ----------
    beam : BeamParameters
    n : int
        How many (1 to MAX_FREQUENCIES = 500).

    Returns
    -------
    ndarray, shape (n,)
    """
    instance("beam", beam, BeamParameters)
    n = _count("n", n)
    return np.arange(1, n + 1) * np.pi * np.sqrt(beam.alpha1)


def _wave_numbers(alpha1: float, alpha2: float, omega):
    """Squared wave numbers (L1, L2) of the bending equations at ``omega`` (array)."""
    omega = np.asarray(omega, dtype=float)
    w2 = omega * omega
    a = alpha1 * alpha2
    b = alpha2 * (1.0 + alpha1) * w2
    c = w2 * (alpha2 * w2 - 1.0)
    disc = np.sqrt((alpha2 * w2 * (1.0 - alpha1)) ** 2 + 4.0 * alpha1 * alpha2 * w2)
    lam2 = (-b - disc) / (2.0 * a)          # always negative, no cancellation
    with np.errstate(divide="ignore", invalid="ignore"):
        lam1 = np.where(lam2 != 0.0, c / (a * lam2), 0.0)  # from L1 L2 = c/a, no cancellation at the cut-off
    return lam1, lam2


def _cs(lam, xi):
    """``C_L(xi) = cosh(sqrt(L) xi)`` and ``S_L(xi) = sinh(sqrt(L) xi)/sqrt(L)``, broadcast."""
    lam = np.asarray(lam, dtype=float)
    xi = np.asarray(xi, dtype=float)
    root = np.sqrt(np.abs(lam))
    arg = root * xi
    small = np.abs(lam) * xi * xi < 1e-6
    safe_root = np.where(root > 0.0, root, 1.0)
    with np.errstate(over="ignore"):    # the hyperbolic branch of a negative L is computed and dropped
        c_pos, s_pos = np.cosh(arg), np.sinh(arg) / safe_root
    c_neg, s_neg = np.cos(arg), np.sin(arg) / safe_root
    c = np.where(lam > 0.0, c_pos, c_neg)
    s = np.where(lam > 0.0, s_pos, s_neg)
    # series for |L| xi^2 small (also the exact limit L = 0)
    x2l = lam * xi * xi
    c_ser = 1.0 + x2l / 2.0 + x2l * x2l / 24.0 + x2l ** 3 / 720.0
    s_ser = xi * (1.0 + x2l / 6.0 + x2l * x2l / 120.0 + x2l ** 3 / 5040.0)
    return np.where(small, c_ser, c), np.where(small, s_ser, s)


def _determinants(alpha1: float, alpha2: float, omega):
    """Scaled symmetric and antisymmetric frequency determinants at ``omega`` (array)."""
    omega = np.asarray(omega, dtype=float)
    lam1, lam2 = _wave_numbers(alpha1, alpha2, omega)
    p1, p2 = lam1 + omega ** 2, lam2 + omega ** 2
    c1, s1 = _cs(lam1, 0.5)
    c2, s2 = _cs(lam2, 0.5)
    scale = 1.0 / (1.0 + np.abs(c1) + np.abs(p1) + np.abs(p2))  # positive: keeps sign, avoids overflow
    d_sym = (s1 * p2 * c2 - s2 * p1 * c1) * scale
    d_anti = (c1 * p2 * lam2 * s2 - c2 * p1 * lam1 * s1) * scale / (1.0 + np.abs(lam1) + np.abs(lam2))
    return d_sym, d_anti


def _bracket_roots(func, omega_grid):
    """Roots of ``func`` (vectorized scalar function) at its sign changes on ``omega_grid``."""
    values = func(omega_grid)
    roots = []
    sign = np.sign(values)
    idx = np.nonzero(sign[:-1] * sign[1:] < 0.0)[0]
    for i in idx:
        lo, hi = omega_grid[i], omega_grid[i + 1]
        roots.append(brentq(lambda w: float(func(np.array(w))), lo, hi, xtol=1e-300, rtol=1e-15, maxiter=200))
    exact = np.nonzero(values == 0.0)[0]
    roots.extend(omega_grid[exact])
    return sorted(roots)


@lru_cache(maxsize=64)
def _bending_roots(alpha1: float, alpha2: float, n: int):
    """First ``n`` elastic bending frequencies with their symmetry flags (True: symmetric); computed once."""
    eb = _euler_bernoulli_roots(n + 1) ** 2 * np.sqrt(alpha1 * alpha2)
    # Timoshenko frequencies lie below the Euler-Bernoulli ones and, high up, near those of a shear beam
    # (wave speed 1: k pi); the scan starts below the smaller of the two and widens until it holds n roots.
    # The lowest elastic root is far above omega_lo, which stays clear of the rigid roots at 0.
    omega_lo = 1e-3 * min(eb[0], 1.0 / np.sqrt(alpha2))
    omega_hi = 1.05 * min(eb[n - 1], (n + 1) * np.pi)
    while True:
        # grid fine against the wave-number phase: both sqrt|L| change by < pi/200 per step
        lam1, lam2 = _wave_numbers(alpha1, alpha2, omega_hi)
        phase = 0.5 * (np.sqrt(abs(lam1)) + np.sqrt(abs(lam2)))
        n_grid = int(max(4000, 400 * phase))
        grid = np.linspace(omega_lo, omega_hi, n_grid)
        sym = _bracket_roots(lambda w: _determinants(alpha1, alpha2, w)[0], grid)
        anti = _bracket_roots(lambda w: _determinants(alpha1, alpha2, w)[1], grid)
        found = sorted([(w, True) for w in sym] + [(w, False) for w in anti])
        if len(found) >= n:
            return tuple(found[:n])
        omega_hi *= 1.5


def bending_frequencies(beam: BeamParameters, n: int) -> np.ndarray:
    """First ``n`` elastic free-free Timoshenko bending frequencies, units 1/t_bar.

    Roots of the analytic frequency equation (module docstring), bracketed on
    a fine grid and refined by Brent's method; valid below and above the
    cut-off frequency ``1/sqrt(alpha2)``.

    Parameters
    ----------
    beam : BeamParameters
    n : int
        How many (1 to MAX_FREQUENCIES = 500).

    Returns
    -------
    ndarray, shape (n,)
    """
    instance("beam", beam, BeamParameters)
    n = _count("n", n)
    return np.array([w for w, _ in _bending_roots(beam.alpha1, beam.alpha2, n)])


@dataclass(frozen=True)
class _BendingMode:
    omega: float
    symmetric: bool
    lam1: float
    lam2: float
    p1: float
    p2: float
    a: float
    b: float


def _bending_mode(alpha1: float, alpha2: float, omega: float, symmetric: bool) -> _BendingMode:
    lam1, lam2 = (float(v) for v in _wave_numbers(alpha1, alpha2, omega))
    p1, p2 = lam1 + omega ** 2, lam2 + omega ** 2
    c1, s1 = (float(v) for v in _cs(lam1, 0.5))
    c2, s2 = (float(v) for v in _cs(lam2, 0.5))
    if symmetric:   # rows: shear (S1, S2), moment (P1 C1, P2 C2)
        rows = np.array([[s1, s2], [p1 * c1, p2 * c2]])
    else:           # rows: shear (C1, C2), moment (P1 L1 S1, P2 L2 S2)
        rows = np.array([[c1, c2], [p1 * lam1 * s1, p2 * lam2 * s2]])
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    # null vector of the (numerically singular) 2x2 matrix: smallest right-singular vector
    _, _, vt = np.linalg.svd(rows)
    a, b = vt[-1]
    return _BendingMode(omega, symmetric, lam1, lam2, p1, p2, float(a), float(b))


def _eval_bending(modes, x, derivative):
    """Unnormalized (w, psi) derivative ``derivative`` of every mode at ``x``: two (len(x), n) arrays."""
    xi = np.asarray(x, dtype=float)[:, None] - 0.5
    lam1 = np.array([m.lam1 for m in modes])
    lam2 = np.array([m.lam2 for m in modes])
    p1 = np.array([m.p1 for m in modes])
    p2 = np.array([m.p2 for m in modes])
    a = np.array([m.a for m in modes])
    b = np.array([m.b for m in modes])
    sym = np.array([m.symmetric for m in modes])
    c1, s1 = _cs(lam1, xi)
    c2, s2 = _cs(lam2, xi)
    # For each basis pair the derivative cycles S -> C -> L S -> L C ...; encode
    # "w = even part" (symmetric) and "w = L * odd part" (antisymmetric).
    def _even(c, s, lam, k):   # k-th derivative of C
        return [c, lam * s, lam * c, lam * lam * s][k]

    def _odd(c, s, lam, k):    # k-th derivative of S
        return [s, c, lam * s, lam * c][k]

    d = derivative
    w_sym = a * _even(c1, s1, lam1, d) + b * _even(c2, s2, lam2, d)
    psi_sym = p1 * a * _odd(c1, s1, lam1, d) + p2 * b * _odd(c2, s2, lam2, d)
    w_anti = a * lam1 * _odd(c1, s1, lam1, d) + b * lam2 * _odd(c2, s2, lam2, d)
    psi_anti = p1 * a * _even(c1, s1, lam1, d) + p2 * b * _even(c2, s2, lam2, d)
    return np.where(sym, w_sym, w_anti), np.where(sym, psi_sym, psi_anti)


@dataclass(frozen=True, eq=False)
class ModalBasis(Basis):
    """Free-free Timoshenko mode shapes, rigid modes excluded (build with :func:`modal_basis`).

    A :class:`~exu_floatbeam.model.basis.Basis` with ``n`` amplitudes per
    field: the axial modes for u, the w- and psi-parts of the bending modes
    for w and psi (separate amplitudes, paper Sec. 4).

    Attributes
    ----------
    alpha1, alpha2 : float
        The beam's nondimensional numbers the basis was built for.
    n : int
        Modes per field.
    axial_frequencies, bending_frequencies : ndarray, shape (n,)
        Elastic frequencies, units 1/t_bar.
    symmetric : ndarray of bool, shape (n,)
        Bending mode symmetric about X1 = 1/2 (w even).
    """

    alpha1: float
    alpha2: float
    n: int
    axial_frequencies: np.ndarray
    bending_frequencies: np.ndarray
    symmetric: np.ndarray
    _modes: tuple
    _scale: np.ndarray

    @property
    def n_modes(self) -> int:
        """Modes per field (the same as ``n``)."""
        return self.n

    @property
    def layout(self) -> FieldLayout:
        """``n`` amplitudes for each of u, w and psi."""
        return FieldLayout(self.n, self.n, self.n)

    def u(self, x, derivative: int = 0) -> np.ndarray:
        """Axial mode shapes ``sqrt(2) cos(k pi X1)`` (or their X1-derivative).

        Parameters
        ----------
        x : array_like, shape (m,)
            Material coordinates X1 (nondimensional, the beam is 0 <= X1 <= 1).
        derivative : {0, 1, 2}
            Order of the X1-derivative.

        Returns
        -------
        ndarray, shape (m, n)
        """
        x = check_stations(x)
        d = check_derivative(derivative)
        k = np.pi * np.arange(1, self.n + 1)
        arg = x[:, None] * k
        val = [np.cos(arg), -k * np.sin(arg), -k * k * np.cos(arg)][d]
        return np.sqrt(2.0) * val

    def w(self, x, derivative: int = 0) -> np.ndarray:
        """Transverse parts ``w_k`` of the bending modes.

        Parameters
        ----------
        x : array_like, shape (m,)
            Material coordinates X1.
        derivative : {0, 1, 2}
            Order of the X1-derivative.

        Returns
        -------
        ndarray, shape (m, n)
        """
        x = check_stations(x)
        return _eval_bending(self._modes, x, check_derivative(derivative))[0] * self._scale

    def psi(self, x, derivative: int = 0) -> np.ndarray:
        """Section-rotation parts ``psi_k`` of the bending modes.

        Parameters
        ----------
        x : array_like, shape (m,)
            Material coordinates X1.
        derivative : {0, 1, 2}
            Order of the X1-derivative.

        Returns
        -------
        ndarray, shape (m, n)
        """
        x = check_stations(x)
        return _eval_bending(self._modes, x, check_derivative(derivative))[1] * self._scale


def modal_basis(beam: BeamParameters, n_modes: int) -> ModalBasis:
    """The first ``n_modes`` axial and ``n_modes`` bending free-free modes of ``beam``.

    Parameters
    ----------
    beam : BeamParameters
    n_modes : int
        Modes per field (1 to MAX_FREQUENCIES = 500; a body of the paper's beam on more than 27 has a singular
        mass matrix, :func:`~exu_floatbeam.model.body.make_body`).

    Returns
    -------
    ModalBasis
        Vectorized evaluators of ``u_k, w_k, psi_k`` and derivatives,
        normalized in the kinetic-energy inner product.
    """
    instance("beam", beam, BeamParameters)
    return _modal_basis(beam, _count("n_modes", n_modes))


def _modal_basis(beam: BeamParameters, n: int) -> ModalBasis:
    """:func:`modal_basis` of checked arguments."""
    a1, a2 = beam.alpha1, beam.alpha2
    roots = _bending_roots(a1, a2, n)
    modes = tuple(_bending_mode(a1, a2, w, sym) for w, sym in roots)
    # normalization by high-order Gauss-Legendre quadrature (modes are entire functions)
    n_q = 64 + 16 * n
    xq, wq = gauss_legendre(n_q)
    w_q, psi_q = _eval_bending(modes, xq, 0)
    norm = np.sqrt(wq @ (w_q ** 2 + a2 * psi_q ** 2))
    w_head, _ = _eval_bending(modes, np.array([1.0]), 0)
    scale = np.sign(w_head[0]) / norm
    scale[scale == 0] = 1.0 / norm[scale == 0]
    return ModalBasis(alpha1=a1, alpha2=a2, n=n,
                      axial_frequencies=np.arange(1, n + 1) * np.pi * np.sqrt(a1),
                      bending_frequencies=np.array([m.omega for m in modes]),
                      symmetric=np.array([m.symmetric for m in modes]),
                      _modes=modes, _scale=scale)


def too_many_modes(basis: ModalBasis, mass: np.ndarray, condition: float, limit: float) -> str:
    """Why the FFRF mass matrix of a body on ``basis`` is singular, and the ``n_modes`` that works for its beam.

    Above the cut-off frequency 1/sqrt(alpha2) the modes' w- and psi-parts, which the basis moves with separate
    amplitudes, nearly repeat each other; the modes of fewer per field are the first ones of these, so the
    largest n whose rows and columns of ``mass`` keep the condition number below ``limit`` is the n that works.

    Parameters
    ----------
    basis : ModalBasis
    mass : ndarray, shape (3 + 3 n, 3 + 3 n)
        The body's mass matrix (rigid coordinates, then a, b, c).
    condition : float
        Its condition number.
    limit : float
        The largest condition number accepted.

    Returns
    -------
    str
        The message of the error.
    """
    lay = basis.layout

    def _prefix_condition(k: int) -> float:
        rows = np.r_[0:3, 3 + np.arange(k), 3 + lay.n_u + np.arange(k), 3 + lay.n_u + lay.n_w + np.arange(k)]
        return np.linalg.cond(mass[np.ix_(rows, rows)])

    works = max((k for k in range(1, basis.n) if _prefix_condition(k) < limit), default=0)
    cut_off = 1.0 / np.sqrt(basis.alpha2)
    above = int(np.count_nonzero(basis.bending_frequencies > cut_off))
    return (f"n_modes = {basis.n} is too many for this beam: the FFRF mass matrix is singular (condition number "
            f"{condition:.3g}). {above} of its {basis.n} bending modes lie above the cut-off frequency "
            f"1/sqrt(alpha2) = {cut_off:.4g}, where the w- and psi-parts of the modes, which the paper's basis "
            f"moves with separate amplitudes, repeat each other; use n_modes <= {works} for this beam")


class FreeFree(BasisFamily):
    """The paper's basis: ``n_modes`` free-free axial modes and ``n_modes`` bending modes (w and psi parts)."""

    name = "free_free"

    def build(self, beam: BeamParameters, n_modes: int) -> Basis:
        """The free-free modes of ``beam`` (:func:`~exu_floatbeam.model.modes.modal_basis`).

        Parameters
        ----------
        beam : BeamParameters
        n_modes : int

        Returns
        -------
        ModalBasis
        """
        return modal_basis(beam, n_modes)
