"""Active muscle couples and the section-rotation damper: the loads of a continuum snake (Gazzola et al. 2018).

Muscle couples (a Scenario's ``muscle_torques``, :class:`MuscleTorques`): an internal couple field

    M(X, t) = r(t) b(sigma) sin(omega t - k sigma + phase),   sigma = 1 - X  (arc length from the head),
    r(t) = min(1, t / t_ramp),   omega = 2 pi / T,

with b a clamped cubic B-spline of the given coefficients on [0, 1] (control points at linspace(0, 1, n - 2),
the knots (0, 0, 0, ..., 1, 1, 1) of PyElastica's ``MuscleTorques(with_spline=True)``), acts on the section
rotation phi = theta + psi(X): its virtual work int_0^1 M dphi' dX gives the generalized force

    Q_q = int_0^1 M(X, t) psibar'(X) dX,    Q_d = Q_theta = 0  (internal: no net force, no net moment),

evaluated as r(t) (sin(omega t + phase) F_s + cos(omega t + phase) F_c) with the constant vectors
F_s = int b cos(k sigma) psibar' dX and F_c = -int b sin(k sigma) psibar' dX (Gauss-Legendre on the basis' pieces).

Section-rotation damping (a Scenario's ``rotation_damping`` c, :class:`RotationDamping`): a torque density
-alpha2 c phi_dot on every section, the rotary inertia alpha2 times the rate c (PyElastica's
``AnalyticalLinearDamper``, whose angular velocities decay at gamma A / I: c = gamma A / I, in 1/t_bar), so

    Q = -D zeta_dot,   D = alpha2 c int_0^1 [1; psibar] [1; psibar]^T dX   on the rows (theta, q),

a constant matrix; it damps the bending rotations and the rigid spin, not the translation or the axial fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline

from ..._validate import FieldsDict, finite_float, positive
from ...errors import ParameterError
from ..body import FloatingBody
from ..quadrature import piecewise_gauss_legendre
from .base import BodyLoad


def spline_amplitude(coefficients) -> BSpline:
    """The clamped cubic B-spline b(sigma) on [0, 1] of ``coefficients`` (module docstring).

    Parameters
    ----------
    coefficients : sequence of float, length >= 4
        The B-spline coefficients (moment, nondimensional: k A G L).

    Returns
    -------
    scipy.interpolate.BSpline
        Not extrapolating (NaN outside [0, 1]).
    """
    c = np.asarray(coefficients, dtype=float)
    controls = np.linspace(0.0, 1.0, len(c) - 2)
    knots = np.concatenate([[0.0] * 3, controls, [1.0] * 3])
    return BSpline(knots, c, 3, extrapolate=False)


@dataclass(frozen=True, kw_only=True)
class MuscleTorques(FieldsDict):
    """A travelling wave of active internal couples (a Scenario's ``muscle_torques``; module docstring).

    All nondimensional (moments in k A G L, time in t_bar, the wave number per body length); for a rod given in SI
    units divide the moments by ``beam.force_scale * beam.length_scale`` and the times by ``beam.time_scale``.

    Parameters
    ----------
    coefficients : tuple of float
        The amplitude spline's coefficients (at least 4, finite), from the head (sigma = 0) to the tail.
    period : float
        T > 0 of the wave.
    wave_number : float
        k [rad per body length] (2 pi / lambda for a wavelength lambda in body lengths).
    phase : float
        Phase shift [rad].
    ramp_time : float or None
        t_ramp > 0 of the linear ramp-up r(t) = min(1, t / t_ramp); None: one period.
    """

    coefficients: tuple = (1.0, 1.0, 1.0, 1.0)
    period: float = 1.0
    wave_number: float = 2.0 * math.pi
    phase: float = 0.0
    ramp_time: float | None = None

    def __post_init__(self):
        try:
            values = tuple(float(c) for c in self.coefficients)
        except (TypeError, ValueError):
            raise ParameterError(f"coefficients must be a sequence of numbers, got {self.coefficients!r}") from None
        if len(values) < 4 or not all(math.isfinite(c) for c in values):
            raise ParameterError(f"coefficients must be at least 4 finite numbers (a cubic spline), "
                                 f"got {self.coefficients!r}")
        object.__setattr__(self, "coefficients", values)
        object.__setattr__(self, "period", positive("period", self.period))
        object.__setattr__(self, "wave_number", finite_float("wave_number", self.wave_number))
        object.__setattr__(self, "phase", finite_float("phase", self.phase))
        ramp = self.period if self.ramp_time is None else positive("ramp_time", self.ramp_time)
        object.__setattr__(self, "ramp_time", ramp)

    @property
    def angular_frequency(self) -> float:
        """omega = 2 pi / T (nondimensional)."""
        return 2.0 * math.pi / self.period

    def ramp(self, t: float) -> float:
        """r(t) = min(1, t / t_ramp) (0 before t = 0).

        Parameters
        ----------
        t : float

        Returns
        -------
        float
        """
        return min(1.0, max(0.0, t / self.ramp_time))

    def couple(self, x, t: float) -> np.ndarray:
        """M(X, t) of the module docstring.

        Parameters
        ----------
        x : array_like, shape (k,)
            Material coordinates X in [0, 1] (tail 0, head 1).
        t : float

        Returns
        -------
        ndarray, shape (k,)
        """
        sigma = np.clip(1.0 - np.asarray(x, dtype=float), 0.0, 1.0)
        b = spline_amplitude(self.coefficients)(sigma)
        return self.ramp(t) * b * np.sin(self.angular_frequency * t - self.wave_number * sigma + self.phase)


def _quadrature(body: FloatingBody, n_points: int | None):
    basis = body.basis
    n = 64 + 16 * basis.n_modes if n_points is None else int(n_points)
    return piecewise_gauss_legendre(n, basis.kinks())


class MuscleCouple(BodyLoad):
    """The muscle couples of a :class:`MuscleTorques` law on a body (module docstring).

    Parameters
    ----------
    body : FloatingBody
    law : MuscleTorques
    n_points : int, optional
        Quadrature points per piece of the basis (default 64 + 16 n).

    Attributes
    ----------
    sin_force, cos_force : ndarray, shape (3 + m,)
        F_s and F_c (zero on the rigid rows).
    """

    name = "muscle couples"

    def __init__(self, body: FloatingBody, law: MuscleTorques, n_points: int | None = None):
        self.body, self.law = body, law
        x, w = _quadrature(body, n_points)
        sigma = 1.0 - x
        weights = w * spline_amplitude(law.coefficients)(np.clip(sigma, 0.0, 1.0))
        slopes = body.basis.psi(x, 1)                          # psibar'(X), (k, n_psi)
        self.sin_force = np.zeros(body.n_coordinates)
        self.cos_force = np.zeros(body.n_coordinates)
        rows = slice(3 + body.layout.psi.start, 3 + body.layout.psi.stop)
        self.sin_force[rows] = (weights * np.cos(law.wave_number * sigma)) @ slopes
        self.cos_force[rows] = -(weights * np.sin(law.wave_number * sigma)) @ slopes

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`BodyLoad.generalized_force` (independent of the state)."""
        law = self.law
        arg = law.angular_frequency * t + law.phase
        return law.ramp(t) * (math.sin(arg) * self.sin_force + math.cos(arg) * self.cos_force)


def rotation_damping_matrix(body: FloatingBody, rate: float, n_points: int | None = None) -> np.ndarray:
    """``D = alpha2 c int [1; psibar] [1; psibar]^T dX`` on the rows (theta, q) (module docstring).

    Parameters
    ----------
    body : FloatingBody
    rate : float
        c >= 0 (nondimensional, 1/t_bar).
    n_points : int, optional
        Quadrature points per piece of the basis (default 64 + 16 n).

    Returns
    -------
    ndarray, shape (1 + m, 1 + m)
    """
    x, w = _quadrature(body, n_points)
    rows = np.zeros((len(x), 1 + body.n_elastic))
    rows[:, 0] = 1.0
    rows[:, 1 + body.layout.psi.start:1 + body.layout.psi.stop] = body.basis.psi(x)
    matrix = body.basis.alpha2 * rate * (rows.T * w) @ rows
    return 0.5 * (matrix + matrix.T)


class RotationDamping(BodyLoad):
    """The section-rotation damper (module docstring): ``Q = -D zeta_dot`` on (theta, q).

    Parameters
    ----------
    body : FloatingBody
    rate : float
        c >= 0 (nondimensional).
    """

    name = "rotation damping"

    def __init__(self, body: FloatingBody, rate: float):
        self.body, self.rate = body, float(rate)
        self.matrix = rotation_damping_matrix(body, self.rate)

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`BodyLoad.generalized_force`."""
        out = np.zeros(self.body.n_coordinates)
        out[2:] = -self.matrix @ zeta_dot[2:]
        return out
