"""Beam parameters and feedback gains (the Scenario is in :mod:`exu_floatbeam.scenario`).

The model is written in the paper's nondimensional units (its eq. (6)):
length ``l``, force ``k A G``, time ``t_bar = l sqrt(rho / (k G))``. In these
units the beam has unit mass per length, axial stiffness ``alpha1 = E/(k G)``,
shear stiffness 1, bending stiffness ``alpha1 * alpha2`` and rotary inertia
``alpha2 = I / (A l^2)``.

"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from ._validate import FieldsDict, finite_float, known_fields, nonnegative, positive
from .errors import ParameterError

# Slenderness l/r below which a body is no beam (Timoshenko theory needs l/h >~ 1, l/r = sqrt(12) l/h for a
# rectangle), and below which the rotary inertia's second spectrum reaches the lowest modes.
MIN_SLENDERNESS = 3.0
QUESTIONABLE_SLENDERNESS = 6.0


def _check_slenderness(beam) -> None:
    r_over_l = math.sqrt(beam.alpha2)
    slenderness = 1.0 / r_over_l
    if slenderness < MIN_SLENDERNESS:
        raise ParameterError(
            f"the beam's slenderness l/r = l/sqrt(I/A) = {slenderness:.3g} (alpha2 = I/(A l^2) = {beam.alpha2:.3g}) "
            f"is below {MIN_SLENDERNESS:g}: this is no beam; check the units of second_moment, area and length "
            f"(e.g. I in mm^4 with A in m^2)")
    if slenderness < QUESTIONABLE_SLENDERNESS:
        warnings.warn(f"the beam's slenderness l/r = {slenderness:.3g} is below {QUESTIONABLE_SLENDERNESS:g}: "
                      f"a beam model of so stubby a body is questionable", stacklevel=4)


@dataclass(frozen=True, kw_only=True)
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
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if self.shear_modulus is None and self.poisson_ratio is None:
            raise ParameterError("give shear_modulus or poisson_ratio, got neither")
        if self.poisson_ratio is not None:
            nu = finite_float("poisson_ratio", self.poisson_ratio)
            if not -1.0 < nu < 0.5:
                raise ParameterError(f"poisson_ratio must lie in (-1, 0.5), got {self.poisson_ratio!r}")
            g_from_nu = self.youngs_modulus / (2.0 * (1.0 + nu))
            if self.shear_modulus is not None:
                g = positive("shear_modulus", self.shear_modulus)
                if not math.isclose(g, g_from_nu, rel_tol=1e-9):
                    raise ParameterError(
                        f"shear_modulus={self.shear_modulus!r} contradicts poisson_ratio={self.poisson_ratio!r} "
                        f"(which gives {g_from_nu!r}); give only one of them")
            object.__setattr__(self, "poisson_ratio", nu)
            object.__setattr__(self, "shear_modulus", g_from_nu)
        else:
            object.__setattr__(self, "shear_modulus", positive("shear_modulus", self.shear_modulus))
        self._check_scales()
        _check_slenderness(self)

    def _check_scales(self) -> None:
        """The nondimensional numbers and the units of eq. (6) within the floating-point range (> 0, finite)."""
        given = (f"length={self.length!r}, youngs_modulus={self.youngs_modulus!r}, "
                 f"shear_modulus={self.shear_modulus!r}, shear_correction={self.shear_correction!r}, "
                 f"density={self.density!r}, area={self.area!r}, second_moment={self.second_moment!r}")
        with np.errstate(over="ignore", under="ignore"):
            numbers = {"alpha1 = E/(k G)": self.alpha1, "alpha2 = I/(A l^2)": self.alpha2,
                       "t_bar = l sqrt(rho/(k G))": self.time_scale, "k A G": self.force_scale,
                       "rho A l": self.mass_scale}
        for name, value in numbers.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ParameterError(f"the beam's {name} = {value!r} is out of the floating-point range with {given}; "
                                     f"give the values in consistent units of moderate size")

    @classmethod
    def nondimensional(cls, *, alpha1: float, alpha2: float) -> BeamParameters:
        """Beam given by the paper's nondimensional numbers (eq. (6)).

        Parameters
        ----------
        alpha1 : float
            ``E / (k G)`` (> 0).
        alpha2 : float
            ``I / (A l^2)``, the squared slenderness ratio inverse ``(r/l)^2`` (> 0).

        Returns
        -------
        BeamParameters
        """
        a1 = positive("alpha1", alpha1)
        a2 = positive("alpha2", alpha2)
        return cls(length=1.0, youngs_modulus=a1, shear_modulus=1.0, shear_correction=1.0,
                   density=1.0, area=1.0, second_moment=a2)

    @property
    def alpha1(self) -> float:
        """``E / (k G)``: axial stiffness in units of the shear stiffness."""
        return float(np.float64(self.youngs_modulus) / self.shear_correction / self.shear_modulus)

    @property
    def alpha2(self) -> float:
        """``I / (A l^2)``: rotary inertia per unit mass and length, nondimensional."""
        return float(np.float64(self.second_moment) / self.area / self.length / self.length)

    @property
    def slenderness(self) -> float:
        """``l / r`` with the radius of gyration ``r = sqrt(I/A)``; equals ``1/sqrt(alpha2)``."""
        return 1.0 / math.sqrt(self.alpha2)

    @property
    def time_scale(self) -> float:
        """Characteristic time ``t_bar = l sqrt(rho / (k G))`` [time]."""
        return float(np.float64(self.length) * np.sqrt(np.float64(self.density) / self.shear_correction
                                                       / self.shear_modulus))

    @property
    def force_scale(self) -> float:
        """Force unit ``k A G`` [force]."""
        return float(np.float64(self.shear_correction) * self.area * self.shear_modulus)

    @property
    def length_scale(self) -> float:
        """Length unit ``l`` [length]."""
        return self.length

    @property
    def mass_scale(self) -> float:
        """Mass unit ``rho A l`` (the beam's mass) [mass]."""
        return float(np.float64(self.density) * self.area * self.length)

    def to_dict(self) -> dict:
        """Plain dict of the constructor arguments (JSON-serializable).

        Returns
        -------
        dict
        """
        d = dataclasses.asdict(self)
        d["poisson_ratio"] = None  # shear_modulus is always set after construction
        return d

    @classmethod
    def from_dict(cls, data: dict) -> BeamParameters:
        """Inverse of :meth:`to_dict`.

        Parameters
        ----------
        data : dict

        Returns
        -------
        BeamParameters
        """
        return cls(**known_fields(cls, data, "BeamParameters"))


def paper_beam() -> BeamParameters:
    """The beam of the paper's Sec. 5 with the defaults the paper left open (docs/model.md).

    nu = 0.3 and k = 5/6 give ``alpha1 = 2 (1 + nu) / k = 3.12``; a rectangular
    section with ``l/h = 10`` gives ``alpha2 = 1/1200``.

    Returns
    -------
    BeamParameters
    """
    return BeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 1200.0)


@dataclass(frozen=True, kw_only=True)
class ControlGains(FieldsDict):
    """Gains of the feedback laws (10a)-(10c), nondimensional, all >= 0.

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
            object.__setattr__(self, f.name, nonnegative(f.name, getattr(self, f.name)))

