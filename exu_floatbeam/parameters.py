"""Beam parameters, feedback gains and simulation scenarios.

The model is written in the paper's nondimensional units (its eq. (6)):
length ``l``, force ``k A G``, time ``t_bar = l sqrt(rho / (k G))``. In these
units the beam has unit mass per length, axial stiffness ``alpha1 = E/(k G)``,
shear stiffness 1, bending stiffness ``alpha1 * alpha2`` and rotary inertia
``alpha2 = I / (A l^2)``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import finite_float
from .errors import ParameterError
from .substrate import Curve, PaperPath, curve_from_dict

MODES = ("quasi_static", "dynamic")
HEAD_FEEDBACKS = ("frame", "section")
SHAPE_FEEDBACKS = ("modal", "nodal")
INTEGRATORS = ("auto", "DOP853", "RK45", "Radau", "BDF", "LSODA")


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as float, or raise ParameterError naming ``name``."""
    return finite_float(name, value, ParameterError)


def check_positive(name: str, value: Any) -> float:
    """Return ``value`` as a finite float > 0, or raise ParameterError."""
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    x = check_finite(name, value) if not _is_nonfinite(value) else math.nan
    if not x > 0.0:
        raise ParameterError(f"{name} must be finite and > 0, got {value!r}")
    return x


def check_nonnegative(name: str, value: Any) -> float:
    """Return ``value`` as a finite float >= 0, or raise ParameterError."""
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    x = check_finite(name, value) if not _is_nonfinite(value) else math.nan
    if not x >= 0.0:
        raise ParameterError(f"{name} must be finite and >= 0, got {value!r}")
    return x


def _is_nonfinite(value: Any) -> bool:
    try:
        return not math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def check_int(name: str, value: Any, minimum: int) -> int:
    """Return ``value`` as an int >= ``minimum``, or raise ParameterError."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ParameterError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise ParameterError."""
    if value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def check_vector2(name: str, value: Any) -> tuple[float, float]:
    """Return ``value`` as a tuple of two finite floats, or raise ParameterError."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"{name} must be a pair of real numbers, got {value!r}") from err
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a pair of finite real numbers, got {value!r}")
    return (float(arr[0]), float(arr[1]))


@dataclass(frozen=True)
class BeamParameters:
    """Uniform Timoshenko beam of rectangular or any other cross-section.

    Build it from physical values (SI or any consistent unit system)::

        BeamParameters(length=0.5, youngs_modulus=2e9, poisson_ratio=0.3,
                       shear_correction=5/6, density=1200, area=2.5e-3,
                       second_moment=5.2e-7)

    or directly in the paper's units with :meth:`nondimensional`.

    Parameters
    ----------
    length : float
        Undeformed length ``l`` [length].
    youngs_modulus : float
        Young's modulus ``E`` (the paper's ``Y``) [force/length^2].
    shear_modulus : float, optional
        Shear modulus ``G``; give it or ``poisson_ratio`` (then ``G = E/(2(1+nu))``).
    poisson_ratio : float, optional
        Poisson's ratio ``nu``, -1 < nu < 0.5.
    shear_correction : float
        Timoshenko shear correction factor ``k`` (5/6 for a rectangle).
    density : float
        Mass density ``rho`` [mass/length^3].
    area : float
        Cross-section area ``A`` [length^2].
    second_moment : float
        Second moment of area ``I`` about the axis normal to the plane [length^4].
    """

    length: float
    youngs_modulus: float
    shear_modulus: float | None = None
    poisson_ratio: float | None = None
    shear_correction: float = 5.0 / 6.0
    density: float = 1.0
    area: float = 1.0
    second_moment: float = 1.0

    def __post_init__(self) -> None:
        for name in ("length", "youngs_modulus", "shear_correction", "density", "area", "second_moment"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        if self.shear_modulus is None and self.poisson_ratio is None:
            raise ParameterError("give shear_modulus or poisson_ratio, got neither")
        if self.poisson_ratio is not None:
            nu = check_finite("poisson_ratio", self.poisson_ratio)
            if not -1.0 < nu < 0.5:
                raise ParameterError(f"poisson_ratio must lie in (-1, 0.5), got {self.poisson_ratio!r}")
            g_from_nu = self.youngs_modulus / (2.0 * (1.0 + nu))
            if self.shear_modulus is not None:
                g = check_positive("shear_modulus", self.shear_modulus)
                if not math.isclose(g, g_from_nu, rel_tol=1e-9):
                    raise ParameterError(
                        f"shear_modulus={self.shear_modulus!r} contradicts poisson_ratio={self.poisson_ratio!r} "
                        f"(which gives {g_from_nu!r}); give only one of them")
            object.__setattr__(self, "poisson_ratio", nu)
            object.__setattr__(self, "shear_modulus", g_from_nu)
        else:
            object.__setattr__(self, "shear_modulus", check_positive("shear_modulus", self.shear_modulus))

    @classmethod
    def nondimensional(cls, *, alpha1: float, alpha2: float) -> "BeamParameters":
        """Beam given by the paper's nondimensional numbers (eq. (6)).

        Parameters
        ----------
        alpha1 : float
            ``E / (k G)`` (> 0).
        alpha2 : float
            ``I / (A l^2)``, the squared slenderness ratio inverse ``(r/l)^2`` (> 0).
        """
        a1 = check_positive("alpha1", alpha1)
        a2 = check_positive("alpha2", alpha2)
        return cls(length=1.0, youngs_modulus=a1, shear_modulus=1.0, shear_correction=1.0,
                   density=1.0, area=1.0, second_moment=a2)

    @property
    def alpha1(self) -> float:
        """``E / (k G)``: axial stiffness in units of the shear stiffness."""
        return self.youngs_modulus / (self.shear_correction * self.shear_modulus)

    @property
    def alpha2(self) -> float:
        """``I / (A l^2)``: rotary inertia per unit mass and length, nondimensional."""
        return self.second_moment / (self.area * self.length ** 2)

    @property
    def slenderness(self) -> float:
        """``l / r`` with the radius of gyration ``r = sqrt(I/A)``; equals ``1/sqrt(alpha2)``."""
        return 1.0 / math.sqrt(self.alpha2)

    @property
    def time_scale(self) -> float:
        """Characteristic time ``t_bar = l sqrt(rho / (k G))`` [time]."""
        return self.length * math.sqrt(self.density / (self.shear_correction * self.shear_modulus))

    @property
    def force_scale(self) -> float:
        """Force unit ``k A G`` [force]."""
        return self.shear_correction * self.area * self.shear_modulus

    @property
    def length_scale(self) -> float:
        """Length unit ``l`` [length]."""
        return self.length

    @property
    def mass_scale(self) -> float:
        """Mass unit ``rho A l`` (the beam's mass) [mass]."""
        return self.density * self.area * self.length

    def to_dict(self) -> dict:
        """Plain dict of the constructor arguments (JSON-serializable)."""
        d = dataclasses.asdict(self)
        d["poisson_ratio"] = None  # shear_modulus is always set after construction
        return d

    @classmethod
    def from_dict(cls, data: dict) -> "BeamParameters":
        """Inverse of :meth:`to_dict`."""
        return cls(**data)


def paper_beam() -> BeamParameters:
    """The beam of the paper's Sec. 5 with the DESIGN E10 defaults.

    nu = 0.3 and k = 5/6 give ``alpha1 = 2 (1 + nu) / k = 3.12``; a rectangular
    section with ``l/h = 10`` gives ``alpha2 = 1/1200``.
    """
    return BeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 1200.0)


@dataclass(frozen=True)
class ControlGains:
    """Gains of the feedback laws (10a)-(10c), nondimensional.

    Parameters
    ----------
    position_gain, velocity_gain : float
        ``kappa_d`` and ``kappa_bar_d`` of the head PD force (10a).
    angle_gain, angular_velocity_gain : float
        ``kappa_theta`` and ``kappa_bar_theta`` of the orientation PD torque (10b).
    shape_gain : float
        ``kappa_b2``, stiffness per unit length of the distributed spring feedback (10c).
    """

    position_gain: float = 2.0
    velocity_gain: float = 3.0
    angle_gain: float = 3.0
    angular_velocity_gain: float = 4.0
    shape_gain: float = 10.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_nonnegative(f.name, getattr(self, f.name)))

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "ControlGains":
        return cls(**data)


@dataclass(frozen=True)
class Scenario:
    """Everything that defines one simulation, shared by both engines.

    Parameters
    ----------
    beam : BeamParameters
        The robot body.
    substrate : Curve
        The path eta(s) (global coordinates, nondimensional).
    gains : ControlGains
        Feedback gains.
    n : int
        Number of mode shapes per field (u, w, psi): 3n elastic coordinates.
    mode : {"quasi_static", "dynamic"}
        ``"dynamic"`` integrates eq. (9); ``"quasi_static"`` drops the
        deformation inertia (paper Sec. 5, DESIGN E11).
    speed : float
        Forward speed ``s_dot`` of the target point, ``s = speed * t`` (DESIGN E4).
    t_end : float
        End time (nondimensional, units of t_bar).
    output_step : float
        Spacing of the stored output times.
    rtol, atol : float
        Tolerances of the time integrator.
    integrator : str
        ``scipy.integrate.solve_ivp`` method of the standalone solver, or
        ``"auto"``: BDF for ``quasi_static`` (the closed loop has a fast real
        pole near -56 for the paper's gains, which makes explicit methods take
        ~20x more steps), DOP853 for ``dynamic`` (undamped elastic modes),
        Radau for ``dynamic`` with ``head_feedback="section"`` (the PD acting
        on the head section's small rotary inertia puts a pole near -1e4).
    n_stations : int or None
        Gauss-Lobatto stations along X1 for the inertia and load quadrature
        (None: an automatic choice that integrates the mode products to ~1e-12).
    gap : (float, float)
        The gap vector g in body-frame components (paper Sec. 4).
    initial_head_offset : (float, float)
        Head start offset from eta(0) along the unit tangent and along its left normal.
    initial_angle_offset : float
        Added to theta_eta(0) for the initial body angle [rad].
    head_feedback : {"frame", "section"}
        Where (10a, 10b) measure and act: the reference frame (paper) or the head cross-section.
    shape_feedback : {"modal", "nodal"}
        (10c) as a generalized force on the w-amplitudes (paper) or as physical
        springs at the stations pulling the axis toward the substrate.
    """

    beam: BeamParameters = field(default_factory=paper_beam)
    substrate: Curve = field(default_factory=PaperPath)
    gains: ControlGains = field(default_factory=ControlGains)
    n: int = 1
    mode: str = "quasi_static"
    speed: float = 0.03
    t_end: float = 500.0
    output_step: float = 0.5
    rtol: float = 1e-8
    atol: float = 1e-10
    integrator: str = "auto"
    n_stations: int | None = None
    gap: tuple[float, float] = (0.0, 0.0)
    initial_head_offset: tuple[float, float] = (0.0, 0.0)
    initial_angle_offset: float = 0.0
    head_feedback: str = "frame"
    shape_feedback: str = "modal"

    def __post_init__(self) -> None:
        if not isinstance(self.beam, BeamParameters):
            raise ParameterError(f"beam must be a BeamParameters, got {type(self.beam).__name__}")
        if not isinstance(self.substrate, Curve):
            raise ParameterError(f"substrate must be a substrate Curve, got {type(self.substrate).__name__}")
        if not isinstance(self.gains, ControlGains):
            raise ParameterError(f"gains must be a ControlGains, got {type(self.gains).__name__}")
        check_int("n", self.n, 1)
        check_choice("mode", self.mode, MODES)
        check_choice("integrator", self.integrator, INTEGRATORS)
        check_choice("head_feedback", self.head_feedback, HEAD_FEEDBACKS)
        check_choice("shape_feedback", self.shape_feedback, SHAPE_FEEDBACKS)
        for name in ("speed", "t_end", "output_step", "rtol", "atol"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        if self.output_step > self.t_end:
            raise ParameterError(f"output_step must be <= t_end={self.t_end!r}, got {self.output_step!r}")
        if self.n_stations is not None:
            check_int("n_stations", self.n_stations, 3)
        object.__setattr__(self, "gap", check_vector2("gap", self.gap))
        object.__setattr__(self, "initial_head_offset", check_vector2("initial_head_offset", self.initial_head_offset))
        object.__setattr__(self, "initial_angle_offset", check_finite("initial_angle_offset", self.initial_angle_offset))

    def initial_placement(self) -> tuple[np.ndarray, float]:
        """Start head position (2,) and body angle: ``eta(0)`` plus the offsets, ``theta_eta(0)`` plus the offset."""
        s0 = 0.0  # the target starts at s = speed * 0
        tangent = self.substrate.tangent(s0)
        normal = np.array([-tangent[1], tangent[0]])
        along, across = self.initial_head_offset
        head = self.substrate.position(s0) + along * tangent + across * normal
        return head, float(self.substrate.angle(s0)) + self.initial_angle_offset

    def replace(self, **changes) -> "Scenario":
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-serializable dict; inverse :meth:`from_dict`."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["beam"] = self.beam.to_dict()
        d["substrate"] = self.substrate.to_dict()
        d["gains"] = self.gains.to_dict()
        d["gap"] = list(self.gap)
        d["initial_head_offset"] = list(self.initial_head_offset)
        return d

    @classmethod
    def from_dict(cls, data: dict) -> "Scenario":
        d = dict(data)
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ParameterError(f"unknown Scenario fields {sorted(unknown)}; expected a subset of {sorted(known)}")
        if "beam" in d:
            d["beam"] = BeamParameters.from_dict(d["beam"])
        if "substrate" in d:
            d["substrate"] = curve_from_dict(d["substrate"])
        if "gains" in d:
            d["gains"] = ControlGains.from_dict(d["gains"])
        for key in ("gap", "initial_head_offset"):
            if key in d:
                d[key] = tuple(d[key])
        return cls(**d)


def paper_scenario(**overrides) -> Scenario:
    """The simulation of the paper's Sec. 5 (with DESIGN E4, E9, E10), fields overridable.

    n = 1, quasi-static deformation, speed 0.03 (so that s = 10 at t = 333 and
    s = 15 at t = 500), gains 2, 3, 3, 4, 10, g = 0, the parabola-then-line path
    on s in [0, 15], start at rest and undeformed with the head at eta(0) and
    theta = theta_eta(0).
    """
    try:
        return Scenario(**overrides)
    except TypeError as err:
        known = sorted(f.name for f in dataclasses.fields(Scenario))
        raise ParameterError(f"paper_scenario got an unknown field ({err}); known fields: {known}") from err
